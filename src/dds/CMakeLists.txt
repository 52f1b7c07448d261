# DDS (Cyclone DDS 0.10): detections on a ROS 2-compatible topic (docs/dds.md). Without Cyclone
# (RANGESIFT_WITH_DDS=OFF) the library is a stub whose open() says so: the daemon builds and runs without DDS, and
# a configuration with dds.enabled = true fails start-up with that message.
if(RANGESIFT_WITH_DDS)
  set(_gen ${CMAKE_CURRENT_BINARY_DIR}/generated)
  set(_gen_c)
  foreach(_type Detection Segment Descriptors)
    set(_idl ${CMAKE_CURRENT_SOURCE_DIR}/idl/${_type}.idl)
    add_custom_command(OUTPUT ${_gen}/${_type}.c ${_gen}/${_type}.h
                       COMMAND ${CMAKE_COMMAND} -E make_directory ${_gen}
                       COMMAND ${RANGESIFT_IDLC} -o ${_gen} ${_idl}
                       DEPENDS ${_idl}
                       COMMENT "idlc ${_type}.idl")
    list(APPEND _gen_c ${_gen}/${_type}.c)
  endforeach()
  # idlc's C output is Cyclone's code, not ours: compiled apart, without our C++ warning flags.
  add_library(rangesift_dds_types STATIC ${_gen_c})
  target_include_directories(rangesift_dds_types PUBLIC ${_gen})
  target_link_libraries(rangesift_dds_types PUBLIC CycloneDDS::ddsc)

  add_library(rangesift_dds participant.cpp cyclone_xml.cpp qos.cpp waiting_reader.cpp detections.cpp
                            segments.cpp descriptors.cpp descriptor_check.cpp worker_link.cpp endpoints.cpp)
  target_link_libraries(rangesift_dds PUBLIC rangesift_base rangesift_config rangesift_net
                        PRIVATE rangesift_dds_types CycloneDDS::ddsc rangesift_flags)
  target_compile_definitions(rangesift_dds PUBLIC RANGESIFT_WITH_DDS=1)
else()
  add_library(rangesift_dds null_dds.cpp cyclone_xml.cpp descriptor_check.cpp)
  target_link_libraries(rangesift_dds PUBLIC rangesift_base rangesift_config rangesift_net PRIVATE rangesift_flags)
  target_compile_definitions(rangesift_dds PUBLIC RANGESIFT_WITH_DDS=0)
endif()
target_include_directories(rangesift_dds PUBLIC ${PROJECT_SOURCE_DIR}/src)
