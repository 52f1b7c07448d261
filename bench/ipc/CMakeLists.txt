add_executable(bench_ring ring_bench.cpp)
target_link_libraries(bench_ring PRIVATE rangesift_ipc rangesift_flags)
add_test(NAME bench_ring_smoke COMMAND bench_ring --smoke)
set_tests_properties(bench_ring_smoke PROPERTIES LABELS bench-smoke)
