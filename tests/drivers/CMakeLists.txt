rangesift_test(test_camera_helpers SOURCES recovery_ladder_test.cpp camera_helpers_test.cpp LIBS rangesift_camera)

if(RANGESIFT_WITH_ARAVIS)
  # In-process Fake interface only: no socket is opened.
  rangesift_test(test_aravis_fake SOURCES aravis_fake_test.cpp LIBS rangesift_aravis PkgConfig::ARAVIS)
endif()
