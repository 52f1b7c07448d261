rangesift_test(test_camera_helpers SOURCES recovery_ladder_test.cpp camera_helpers_test.cpp LIBS rangesift_camera)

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
