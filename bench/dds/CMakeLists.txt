# Segment round trip over Cyclone DDS to `rangesift worker` processes vs on board (docs/dds.md, bench/results/dds.md).
if(RANGESIFT_WITH_DDS AND TARGET rangesift)
  add_executable(bench_dds main.cpp transport.cpp)
  target_include_directories(bench_dds PRIVATE ${PROJECT_SOURCE_DIR}/src ${CLI11_INCLUDE_DIR})
  target_link_libraries(bench_dds PRIVATE rangesift_daemon rangesift_dds rangesift_sift rangesift_search rangesift_db
                                          rangesift_config rangesift::opencv_imgproc rangesift::opencv_core rangesift_flags)
  add_dependencies(bench_dds rangesift rangesift_demo rangesift_delay_line)
  add_test(NAME bench_dds_smoke COMMAND bench_dds --smoke --cli $<TARGET_FILE:rangesift>
                                        --delay-line $<TARGET_FILE:rangesift_delay_line>
                                        --config ${CMAKE_BINARY_DIR}/config/demo.toml)
  set_tests_properties(bench_dds_smoke PROPERTIES LABELS bench-smoke TIMEOUT 120)
endif()
