rangesift_test(test_daemon SOURCES watchdog_test.cpp scene_test.cpp LIBS rangesift_daemon)
# Its own binary: the counting operator new must not leak into other tests.
# With a remote searcher (`rangesift worker`) in a private network namespace (netns.cpp) too.
rangesift_test(test_daemon_alloc SOURCES alloc_test.cpp ${PROJECT_SOURCE_DIR}/tests/drivers/netns.cpp
               LIBS rangesift_daemon LABELS functional)
target_include_directories(test_daemon_alloc PRIVATE ${PROJECT_SOURCE_DIR}/tests)  # support/, drivers/netns.hpp
add_dependencies(test_daemon_alloc rangesift_demo rangesift)
target_compile_definitions(test_daemon_alloc PRIVATE RANGESIFT_DEMO_CONFIG_PATH="${CMAKE_BINARY_DIR}/config/demo.toml"
                                                     RANGESIFT_CLI_PATH="$<TARGET_FILE:rangesift>")
# Camera control in the daemon: mailbox to the capture threads, SIGHUP reload plan, USB wiring.
rangesift_test(test_daemon_camera_control SOURCES camera_control_test.cpp LIBS rangesift_daemon)
add_dependencies(test_daemon_camera_control rangesift_demo)
target_compile_definitions(test_daemon_camera_control PRIVATE
                           RANGESIFT_DEMO_CONFIG_PATH="${CMAKE_BINARY_DIR}/config/demo.toml")
# [calibration] reaches the segment stage: the demo pipeline in-process with and without a pinhole calibration.
rangesift_test(test_daemon_calibration SOURCES calibration_stage_test.cpp LIBS rangesift_daemon LABELS functional)
add_dependencies(test_daemon_calibration rangesift_demo)
target_compile_definitions(test_daemon_calibration PRIVATE
                           RANGESIFT_DEMO_CONFIG_PATH="${CMAKE_BINARY_DIR}/config/demo.toml")
# Start/stop loops of the demo pipeline in-process: the tsan phase of tests/run-all.sh runs it (label concurrency).
rangesift_test(test_daemon_start_stop SOURCES start_stop_test.cpp LIBS rangesift_daemon LABELS concurrency)
add_dependencies(test_daemon_start_stop rangesift_demo)
target_compile_definitions(test_daemon_start_stop PRIVATE
                           RANGESIFT_DEMO_CONFIG_PATH="${CMAKE_BINARY_DIR}/config/demo.toml")
