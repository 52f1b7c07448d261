rangesift_test(test_camera_helpers SOURCES recovery_ladder_test.cpp camera_helpers_test.cpp control_protocol_test.cpp
               LIBS rangesift_camera)

# V4L2 against the in-process fake UVC device; libv4lconvert (libv4l-dev) is the conversion reference and
# OpenCV imgcodecs reads the real frames from ../shared/data (test-only dependencies).
pkg_check_modules(V4LCONVERT IMPORTED_TARGET libv4lconvert)
if(V4LCONVERT_FOUND AND TARGET rangesift::opencv_imgcodecs)
  rangesift_test(test_v4l2 SOURCES v4l2_test.cpp fake_uvc_device.cpp
                 LIBS rangesift_v4l2 rangesift_camera_factory PkgConfig::V4LCONVERT rangesift::opencv_imgcodecs
                      rangesift::opencv_imgproc rangesift::opencv_core)
endif()

if(RANGESIFT_WITH_ARAVIS)
  # In-process Fake interface only: no socket is opened.
  rangesift_test(test_aravis_fake SOURCES aravis_fake_test.cpp LIBS rangesift_aravis PkgConfig::ARAVIS)
endif()

if(RANGESIFT_WITH_ARAVIS)
  # GigE Vision against the in-process ArvGvFakeCamera simulator. The test process moves itself into a private
  # network namespace with only lo up before it starts (netns.cpp); exit code 77 = skipped (no CAP_SYS_ADMIN).
  add_executable(test_aravis_gige aravis_gige_test.cpp netns.cpp)
  target_link_libraries(test_aravis_gige PRIVATE rangesift_aravis PkgConfig::ARAVIS GTest::gtest rangesift_flags)
  target_compile_definitions(test_aravis_gige PRIVATE RANGESIFT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(test_aravis_gige DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "unit;network" SKIP_RETURN_CODE 77)
endif()

rangesift_test(test_usb SOURCES usb_test.cpp LIBS rangesift_usb)
