# Reliability (issue #11): the fault matrix and the soak, rangesiftd as a subprocess on the synthetic demo.
# Each binary is one CTest test (not discovered per case) so its summary table is printed once, at its end.
foreach(t fault_matrix soak)
  add_executable(test_reliability_${t} ${t}_test.cpp)
  target_include_directories(test_reliability_${t} PRIVATE ${PROJECT_SOURCE_DIR}/tests/functional
                                                          ${PROJECT_SOURCE_DIR}/tests/tap)
  target_link_libraries(test_reliability_${t} PRIVATE rangesift_daemon rangesift_net rangesift_tap GTest::gtest
                                                      GTest::gtest_main rangesift_flags)
  target_compile_definitions(test_reliability_${t} PRIVATE
    RANGESIFTD_PATH="$<TARGET_FILE:rangesiftd>" RANGESIFT_CLI_PATH="$<TARGET_FILE:rangesift>"
    RANGESIFT_DEMO_CONFIG_PATH="${CMAKE_BINARY_DIR}/config/demo.toml" RANGESIFT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(test_reliability_${t} rangesiftd rangesift rangesift_demo)
  add_test(NAME reliability_${t} COMMAND test_reliability_${t})
endforeach()
# Serial: they measure rates, RSS and timings of a daemon, and a parallel run skews that. The disk-full-while-recording
# row starts the host's one RouDi (with iceoryx), like tests/tap: the "roudi" resource lock.
set_tests_properties(reliability_fault_matrix PROPERTIES LABELS functional TIMEOUT 300 RUN_SERIAL TRUE
                     RESOURCE_LOCK roudi)
# CI: RANGESIFT_SOAK_SECONDS (default 32). The long run: RANGESIFT_SOAK_FRAMES=1000000 (see soak_test.cpp).
set_tests_properties(reliability_soak PROPERTIES LABELS functional TIMEOUT 180 RUN_SERIAL TRUE)
