if(NOT RANGESIFT_WITH_ICEORYX)
  return()
endif()
add_executable(bench_tap tap_bench.cpp)
target_link_libraries(bench_tap PRIVATE rangesift_tap rangesift_flags)
target_compile_definitions(bench_tap PRIVATE RANGESIFT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_test(NAME bench_tap_smoke COMMAND bench_tap --smoke)
# Every wait in it is bounded; when iox-roudi cannot start it says why and exits 77 (reported as skipped).
set_tests_properties(bench_tap_smoke PROPERTIES LABELS bench-smoke RESOURCE_LOCK roudi TIMEOUT 120 SKIP_RETURN_CODE 77)
