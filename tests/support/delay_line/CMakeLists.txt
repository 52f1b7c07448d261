# rangesift_delay_line: a userspace netem between two TAP devices, for tests and benchmarks on kernels without
# sch_netem (README.md). Test support only: not installed, not part of the daemon.
add_executable(rangesift_delay_line main.cpp)
target_include_directories(rangesift_delay_line PRIVATE ${CLI11_INCLUDE_DIR})
target_link_libraries(rangesift_delay_line PRIVATE rangesift_flags)

rangesift_test(test_delay_line SOURCES delay_line_test.cpp ${PROJECT_SOURCE_DIR}/tests/drivers/netns.cpp
               LIBS rangesift_base LABELS functional)
target_include_directories(test_delay_line PRIVATE ${PROJECT_SOURCE_DIR}/tests ${PROJECT_SOURCE_DIR}/tests/drivers
                           ${PROJECT_SOURCE_DIR}/tests/functional ${PROJECT_SOURCE_DIR}/src)
add_dependencies(test_delay_line rangesift_delay_line)
target_compile_definitions(test_delay_line PRIVATE DELAY_LINE_PATH="$<TARGET_FILE:rangesift_delay_line>")
