# Driver pixel conversions vs libv4lconvert, and the cost of MJPEG decoding (see bench/results/drivers.md).
pkg_check_modules(V4LCONVERT_BENCH IMPORTED_TARGET libv4lconvert)
if(V4LCONVERT_BENCH_FOUND AND TARGET rangesift::opencv_imgcodecs)
  add_executable(bench_convert bench_convert.cpp)
  target_link_libraries(bench_convert PRIVATE rangesift_camera PkgConfig::V4LCONVERT_BENCH rangesift::opencv_imgcodecs
                        rangesift::opencv_imgproc rangesift::opencv_core rangesift_flags)
  target_compile_definitions(bench_convert PRIVATE RANGESIFT_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
  add_test(NAME bench_convert_smoke COMMAND bench_convert --smoke)
  set_tests_properties(bench_convert_smoke PROPERTIES LABELS bench-smoke)
endif()
