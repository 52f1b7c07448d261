# DDS output (src/dds): unit pieces, the round trip in a private network namespace, and rangesiftd publishing
# the same results on DDS as on UDP (also in a private network namespace, loopback only).
rangesift_test(test_dds SOURCES dds_test.cpp ${PROJECT_SOURCE_DIR}/tests/drivers/netns.cpp
               LIBS rangesift_dds rangesift_config)
target_include_directories(test_dds PRIVATE ${PROJECT_SOURCE_DIR}/tests/drivers)
if(RANGESIFT_WITH_DDS)
  # The idlc types and Cyclone's C API: a malformed sample written past our writer's checks, to test the reader's.
  target_link_libraries(test_dds PRIVATE rangesift_dds_types CycloneDDS::ddsc)
  target_compile_definitions(test_dds PRIVATE RANGESIFT_RAW_DDS=1)
endif()

if(TARGET rangesiftd)
  rangesift_test(test_dds_daemon SOURCES dds_daemon_test.cpp ${PROJECT_SOURCE_DIR}/tests/drivers/netns.cpp
                 LIBS rangesift_daemon rangesift_dds LABELS functional)
  target_include_directories(test_dds_daemon PRIVATE ${PROJECT_SOURCE_DIR}/tests/drivers
                             ${PROJECT_SOURCE_DIR}/tests/functional)
  add_dependencies(test_dds_daemon rangesiftd rangesift rangesift_demo)
  target_compile_definitions(test_dds_daemon PRIVATE
    RANGESIFTD_PATH="$<TARGET_FILE:rangesiftd>" RANGESIFT_CLI_PATH="$<TARGET_FILE:rangesift>"
    RANGESIFT_DEMO_CONFIG_PATH="${CMAKE_BINARY_DIR}/config/demo.toml")
endif()

if(TARGET rangesift)
  rangesift_test(test_dds_worker SOURCES dds_worker_test.cpp ${PROJECT_SOURCE_DIR}/tests/drivers/netns.cpp
                 LIBS rangesift_daemon rangesift_dds LABELS functional)
  target_include_directories(test_dds_worker PRIVATE ${PROJECT_SOURCE_DIR}/tests ${PROJECT_SOURCE_DIR}/tests/drivers
                             ${PROJECT_SOURCE_DIR}/tests/functional)
  add_dependencies(test_dds_worker rangesift rangesift_demo)
  target_compile_definitions(test_dds_worker PRIVATE
    RANGESIFTD_PATH="$<TARGET_FILE:rangesiftd>" RANGESIFT_CLI_PATH="$<TARGET_FILE:rangesift>"
    RANGESIFT_DEMO_CONFIG_PATH="${CMAKE_BINARY_DIR}/config/demo.toml")
endif()

if(TARGET rangesiftd AND TARGET rangesift)
  # [offload] remote: rangesiftd and two `rangesift worker`s in network namespaces of the test's own (bridge + veth).
  rangesift_test(test_dds_offload SOURCES dds_offload_test.cpp ${PROJECT_SOURCE_DIR}/tests/drivers/netns.cpp
                 LIBS rangesift_daemon rangesift_dds LABELS functional)
  target_include_directories(test_dds_offload PRIVATE ${PROJECT_SOURCE_DIR}/tests ${PROJECT_SOURCE_DIR}/tests/drivers
                             ${PROJECT_SOURCE_DIR}/tests/functional)
  add_dependencies(test_dds_offload rangesiftd rangesift rangesift_demo rangesift_delay_line)
  target_compile_definitions(test_dds_offload PRIVATE DELAY_LINE_PATH="$<TARGET_FILE:rangesift_delay_line>"
    RANGESIFTD_PATH="$<TARGET_FILE:rangesiftd>" RANGESIFT_CLI_PATH="$<TARGET_FILE:rangesift>"
    RANGESIFT_DEMO_CONFIG_PATH="${CMAKE_BINARY_DIR}/config/demo.toml")
endif()
