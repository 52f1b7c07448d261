# Functional tests: rangesiftd and rangesift as subprocesses, real sockets on 127.0.0.1 and unix sockets.
rangesift_test(test_functional_daemon SOURCES daemon_test.cpp LIBS rangesift_daemon LABELS functional)
add_dependencies(test_functional_daemon rangesiftd rangesift rangesift_demo)
target_compile_definitions(test_functional_daemon PRIVATE
  RANGESIFTD_PATH="$<TARGET_FILE:rangesiftd>" RANGESIFT_CLI_PATH="$<TARGET_FILE:rangesift>"
  RANGESIFT_DEMO_CONFIG_PATH="${CMAKE_BINARY_DIR}/config/demo.toml"
  RANGESIFT_DECODER_PATH="${CMAKE_CURRENT_SOURCE_DIR}/decode_results.py")
