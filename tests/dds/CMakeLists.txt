# DDS output (src/dds): unit pieces, the round trip in a private network namespace, and rangesiftd publishing
# the same results on DDS as on UDP (also in a private network namespace, loopback only).
rangesift_test(test_dds SOURCES dds_test.cpp ${PROJECT_SOURCE_DIR}/tests/drivers/netns.cpp
               LIBS rangesift_dds rangesift_config)
target_include_directories(test_dds PRIVATE ${PROJECT_SOURCE_DIR}/tests/drivers)

