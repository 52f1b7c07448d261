# Our own SIFT. Links only OpenCV core + imgproc (colour conversion) and Highway; the OpenCV features2d and VLFeat
# references are for tests and benchmarks only.
add_library(rangesift_sift
  sifter.cpp
  keypoint_ops.cpp
  kernels_scalar.cpp
  kernels_simd.cpp)
target_include_directories(rangesift_sift PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(rangesift_sift
  PUBLIC rangesift_base rangesift::opencv_core
  PRIVATE rangesift::opencv_imgproc PkgConfig::HWY rangesift_flags)
