# Speed against OpenCV features2d and VLFeat (references: benchmark-only dependencies).
if(RANGESIFT_REFERENCES AND TARGET rangesift::opencv_features2d AND TARGET rangesift::opencv_imgcodecs AND VLFEAT_LIBRARY)
  add_executable(bench_sift bench_sift.cpp)
  target_include_directories(bench_sift PRIVATE ${VLFEAT_INCLUDE_DIR})
  target_compile_definitions(bench_sift PRIVATE RANGESIFT_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
  target_link_libraries(bench_sift PRIVATE rangesift_sift rangesift::opencv_features2d rangesift::opencv_imgcodecs
                        rangesift::opencv_imgproc rangesift::opencv_core ${VLFEAT_LIBRARY} rangesift_flags)
  add_test(NAME bench_sift_smoke COMMAND bench_sift --smoke)
  set_tests_properties(bench_sift_smoke PROPERTIES LABELS bench-smoke)
endif()

# Quality table (ours vs OpenCV vs VLFeat); shares the evaluation code with tests/sift.
if(RANGESIFT_REFERENCES AND TARGET rangesift::opencv_features2d AND TARGET rangesift::opencv_imgcodecs AND VLFEAT_LIBRARY)
  add_executable(sift_quality sift_quality.cpp ${PROJECT_SOURCE_DIR}/tests/sift/sift_eval.cpp
                              ${PROJECT_SOURCE_DIR}/tests/sift/sift_references.cpp)
  target_include_directories(sift_quality PRIVATE ${PROJECT_SOURCE_DIR}/tests/sift ${VLFEAT_INCLUDE_DIR})
  target_compile_definitions(sift_quality PRIVATE RANGESIFT_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
  target_link_libraries(sift_quality PRIVATE rangesift_sift rangesift::opencv_features2d rangesift::opencv_imgcodecs
                        rangesift::opencv_imgproc rangesift::opencv_core ${VLFEAT_LIBRARY} rangesift_flags)
  add_test(NAME sift_quality_smoke COMMAND sift_quality --smoke)
  set_tests_properties(sift_quality_smoke PROPERTIES LABELS bench-smoke)
endif()
