if(NOT RANGESIFT_WITH_ICEORYX)
  return()
endif()
add_executable(tap_test_consumer tap_consumer_main.cpp)
target_link_libraries(tap_test_consumer PRIVATE rangesift_tap rangesift_record_format iceoryx_posh::iceoryx_posh
                      rangesift_flags)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # iceoryx 2.0's inline headers trip g++ 12 flow warnings inside iceoryx code (as in src/tap).
  set_source_files_properties(tap_consumer_main.cpp PROPERTIES
                              COMPILE_OPTIONS "-Wno-null-dereference;-Wno-array-bounds;-Wno-stringop-overflow;-Wno-stringop-overread")
endif()

# Not rangesift_test(): every test here starts the host's one RouDi, so they hold the CTest resource "roudi"
# and never run concurrently with each other.
add_executable(test_tap tap_test.cpp)
target_link_libraries(test_tap PRIVATE rangesift_tap rangesift_record_format GTest::gtest GTest::gtest_main rangesift_flags)
target_compile_definitions(test_tap PRIVATE RANGESIFT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                            TAP_CONSUMER_PATH="$<TARGET_FILE:tap_test_consumer>")
add_dependencies(test_tap tap_test_consumer)
gtest_discover_tests(test_tap DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "functional" RESOURCE_LOCK roudi TIMEOUT 120)

# Issue #11 fault rows (RouDi absent/killed/restarted; consumer SIGKILLed holding samples) against rangesiftd.
if(TARGET rangesiftd)
  add_executable(test_tap_daemon daemon_faults_test.cpp)
  target_link_libraries(test_tap_daemon PRIVATE rangesift_daemon GTest::gtest GTest::gtest_main rangesift_flags)
  target_compile_definitions(test_tap_daemon PRIVATE RANGESIFT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    TAP_CONSUMER_PATH="$<TARGET_FILE:tap_test_consumer>" RANGESIFTD_PATH="$<TARGET_FILE:rangesiftd>"
    RANGESIFT_DEMO_CONFIG_PATH="${CMAKE_BINARY_DIR}/config/demo.toml")
  add_dependencies(test_tap_daemon tap_test_consumer rangesiftd rangesift_demo)
  gtest_discover_tests(test_tap_daemon DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "functional" RESOURCE_LOCK roudi
                       TIMEOUT 180)
endif()
