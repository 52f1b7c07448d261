# UVC colour and depth cameras through V4L2 (linux/videodev2.h), behind DeviceOps so tests run on a fake device.
add_library(rangesift_v4l2 device_ops.cpp v4l2_camera.cpp)
target_include_directories(rangesift_v4l2 PUBLIC ${PROJECT_SOURCE_DIR}/drivers ${PROJECT_SOURCE_DIR}/src)
# libv4lconvert (libv4l-dev) decodes MJPEG, and only when a camera's options.mjpeg = "decode".
pkg_check_modules(V4LCONVERT REQUIRED IMPORTED_TARGET libv4lconvert)
target_link_libraries(rangesift_v4l2 PUBLIC rangesift_camera PRIVATE PkgConfig::V4LCONVERT rangesift_flags)
