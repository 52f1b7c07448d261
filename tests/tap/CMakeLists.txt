if(NOT RANGESIFT_WITH_ICEORYX)
  return()
endif()
add_executable(tap_test_consumer tap_consumer_main.cpp)
target_link_libraries(tap_test_consumer PRIVATE rangesift_tap rangesift_record_format rangesift_flags)

# Not rangesift_test(): every test here starts the host's one RouDi, so they hold the CTest resource "roudi"
# and never run concurrently with each other.
add_executable(test_tap tap_test.cpp)
target_link_libraries(test_tap PRIVATE rangesift_tap rangesift_record_format GTest::gtest GTest::gtest_main rangesift_flags)
target_compile_definitions(test_tap PRIVATE RANGESIFT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                            TAP_CONSUMER_PATH="$<TARGET_FILE:tap_test_consumer>")
add_dependencies(test_tap tap_test_consumer)
gtest_discover_tests(test_tap DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "functional" RESOURCE_LOCK roudi TIMEOUT 120)
