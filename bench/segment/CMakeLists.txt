# Segmentation + projection + rescale per frame (p50/p99/max, wall and thread-CPU time, heap allocations per frame),
# against our single-octave SIFT on the rescaled segments, and OpenCV SIFT when the features2d reference is available.
add_executable(bench_segment segment_bench.cpp)
target_link_libraries(bench_segment PRIVATE rangesift_segment rangesift_segment_synthetic rangesift_sift rangesift_base
                                            rangesift_flags)
target_include_directories(bench_segment PRIVATE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/tests)  # + counting allocator
if(RANGESIFT_REFERENCES AND TARGET rangesift::opencv_features2d)
  target_link_libraries(bench_segment PRIVATE rangesift::opencv_features2d)
  target_compile_definitions(bench_segment PRIVATE RANGESIFT_BENCH_SIFT=1)
endif()
if(RANGESIFT_WITH_IMGCODECS)
  target_link_libraries(bench_segment PRIVATE rangesift::opencv_imgcodecs)
  target_compile_definitions(bench_segment PRIVATE RANGESIFT_BENCH_IMGCODECS=1
                                                   RANGESIFT_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
endif()
add_test(NAME bench_segment_smoke COMMAND bench_segment --smoke)
set_tests_properties(bench_segment_smoke PROPERTIES LABELS bench-smoke)

# Fuser::process per frame under random arrival jitter against "latest of each" pairing (bench/segment holds it: the
# fusion stage feeds segmentation and bench/CMakeLists.txt lists no fusion folder).
add_executable(bench_fuser fuser_bench.cpp)
target_link_libraries(bench_fuser PRIVATE rangesift_fusion rangesift_base rangesift_flags)
target_include_directories(bench_fuser PRIVATE ${PROJECT_SOURCE_DIR}/src)
add_test(NAME bench_fuser_smoke COMMAND bench_fuser --smoke)
set_tests_properties(bench_fuser_smoke PROPERTIES LABELS bench-smoke)
