# Thesis chapters 9-10: speed and quality of range-enhanced SIFT on the synthetic poster workload and on real images.
if(TARGET rangesift_sift AND TARGET rangesift_segment AND TARGET rangesift_search AND TARGET rangesift_db
   AND TARGET rangesift_config AND TARGET rangesift AND RANGESIFT_WITH_IMGCODECS)
  # The synthetic scene renderer is the daemon's own (src/daemon/scene.cpp), compiled in directly so the benchmark
  # needs only the stages, not the daemon's threads.
  add_executable(bench_thesis main.cpp workload.cpp quality.cpp ${PROJECT_SOURCE_DIR}/src/daemon/scene.cpp)
  target_include_directories(bench_thesis PRIVATE ${PROJECT_SOURCE_DIR} ${CLI11_INCLUDE_DIR})
  # The databases are built by the product's CLI (`rangesift db build`), as the thesis' setup says.
  target_compile_definitions(bench_thesis PRIVATE RANGESIFT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                  RANGESIFT_CLI="$<TARGET_FILE:rangesift>")
  add_dependencies(bench_thesis rangesift)
  target_link_libraries(bench_thesis PRIVATE rangesift_sift rangesift_segment rangesift_search rangesift_db
                                             rangesift_config rangesift::opencv_imgcodecs rangesift::opencv_imgproc
                                             rangesift::opencv_core rangesift_flags)
  add_test(NAME bench_thesis_smoke COMMAND bench_thesis --smoke --out ${CMAKE_CURRENT_BINARY_DIR}/smoke)
  set_tests_properties(bench_thesis_smoke PROPERTIES LABELS bench-smoke TIMEOUT 600
                       ENVIRONMENT RANGESIFT_DATA_DIR=${PROJECT_SOURCE_DIR}/../shared/data)
endif()
