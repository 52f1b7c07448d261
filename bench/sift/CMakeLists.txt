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
