# USB device management for UVC cameras (libusb-1.0): discovery by VID:PID / port path, hotplug, port reset.
add_library(rangesift_usb usb_manager.cpp usb_reset_camera.cpp)
target_include_directories(rangesift_usb PUBLIC ${PROJECT_SOURCE_DIR}/drivers ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(rangesift_usb PUBLIC rangesift_camera PRIVATE PkgConfig::LIBUSB rangesift_flags)
