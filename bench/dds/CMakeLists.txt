# Segment round trip over Cyclone DDS to `rangesift worker` processes vs on board (docs/dds.md, bench/results/dds.md).
if(RANGESIFT_WITH_DDS AND TARGET rangesift)
  add_executable(bench_dds main.cpp transport.cpp)
  target_include_directories(bench_dds PRIVATE ${PROJECT_SOURCE_DIR}/src ${CLI11_INCLUDE_DIR})
  target_link_libraries(bench_dds PRIVATE rangesift_daemon rangesift_dds rangesift_sift rangesift_search rangesift_db
                                          rangesift_config rangesift::opencv_imgproc rangesift::opencv_core rangesift_flags)
  add_dependencies(bench_dds rangesift rangesift_demo rangesift_delay_line)
  if(TARGET rangesift_tap_shm)  # --shm: the RouDi probe, a RouDi configuration, and a fixed-size type to loan
    set(_gen ${CMAKE_CURRENT_BINARY_DIR}/generated)
    add_custom_command(OUTPUT ${_gen}/Blob.c ${_gen}/Blob.h
                       COMMAND ${CMAKE_COMMAND} -E make_directory ${_gen}
                       COMMAND ${RANGESIFT_IDLC} -o ${_gen} ${CMAKE_CURRENT_SOURCE_DIR}/idl/Blob.idl
                       DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/idl/Blob.idl
                       COMMENT "idlc Blob.idl")
    add_library(bench_dds_types STATIC ${_gen}/Blob.c)  # idlc's C: Cyclone's code, without our warning flags
    target_include_directories(bench_dds_types PUBLIC ${_gen})
    target_link_libraries(bench_dds_types PUBLIC CycloneDDS::ddsc)
    target_sources(bench_dds PRIVATE loaned.cpp)
    target_link_libraries(bench_dds PRIVATE rangesift_tap_shm bench_dds_types CycloneDDS::ddsc)
    target_compile_definitions(bench_dds PRIVATE RANGESIFT_BENCH_SHM=1
                               RANGESIFT_BENCH_ROUDI_CONFIG="${CMAKE_CURRENT_SOURCE_DIR}/roudi_shm.toml")
    set(_shm --shm)  # the smoke starts its own RouDi: never beside the tap tests' (their lock)
    set(_lock RESOURCE_LOCK roudi)
  endif()
  add_test(NAME bench_dds_smoke COMMAND bench_dds --smoke ${_shm} --cli $<TARGET_FILE:rangesift>
                                        --delay-line $<TARGET_FILE:rangesift_delay_line>
                                        --config ${CMAKE_BINARY_DIR}/config/demo.toml)
  set_tests_properties(bench_dds_smoke PROPERTIES LABELS bench-smoke TIMEOUT 120 ${_lock})
endif()
