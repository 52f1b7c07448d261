if(NOT RANGESIFT_WITH_ICEORYX)
  return()
endif()
add_executable(bench_tap tap_bench.cpp)
target_link_libraries(bench_tap PRIVATE rangesift_tap rangesift_flags)
target_compile_definitions(bench_tap PRIVATE RANGESIFT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_test(NAME bench_tap_smoke COMMAND bench_tap --smoke)
# Every wait in it is bounded; when iox-roudi cannot start it says why and exits 77 (reported as skipped).
set_tests_properties(bench_tap_smoke PROPERTIES LABELS bench-smoke RESOURCE_LOCK roudi TIMEOUT 120 SKIP_RETURN_CODE 77)
# The taps' cost on the whole pipeline (rangesift-bench --taps, off / no consumer / one consumer): 2 s per run here.
if(TARGET rangesift_daemon)  # rangesift-bench (bench/target) is built from it
  add_test(NAME bench_pipeline_tap_smoke COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/pipeline_tap.sh ${PROJECT_BINARY_DIR} 2)
  set_tests_properties(bench_pipeline_tap_smoke PROPERTIES LABELS bench-smoke RESOURCE_LOCK roudi TIMEOUT 180 SKIP_RETURN_CODE 77)
endif()
