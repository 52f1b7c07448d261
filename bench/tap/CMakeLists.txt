if(NOT RANGESIFT_WITH_ICEORYX)
  return()
endif()
add_executable(bench_tap tap_bench.cpp)
target_link_libraries(bench_tap PRIVATE rangesift_tap rangesift_flags)
target_compile_definitions(bench_tap PRIVATE RANGESIFT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_test(NAME bench_tap_smoke COMMAND bench_tap --smoke)
# DISABLED: when iox-roudi fails to start (a stale RouDi on the machine) the benchmark reports it and then hangs
# instead of exiting; re-enable once it exits on that path. Run it by hand: bench_tap --smoke.
set_tests_properties(bench_tap_smoke PROPERTIES LABELS bench-smoke RESOURCE_LOCK roudi TIMEOUT 120 DISABLED TRUE)
