# The `rangesift` CLI: one <verb>_command.cpp per verb, registered in commands.cpp; each verb links the
# library of its concern. Image files are read through imgcodecs only when RANGESIFT_WITH_IMGCODECS (host
# builds); without it the verbs that need images say so (sift reads PGM/PPM itself).
add_executable(rangesift
  main.cpp commands.cpp
  build_info_command.cpp
  camera_command.cpp      # camera list / camera set
  config_command.cpp      # config check
  db_command.cpp          # db build|add|remove|list|inspect|verify
  dds_command.cpp         # dds listen
  object_images.cpp
  demo_command.cpp
  listen_command.cpp
  result_printer.cpp
  match_command.cpp
  play_command.cpp
  segment_command.cpp
  sift_command.cpp
  status_command.cpp
  worker_command.cpp)     # worker (remote SIFT + search over DDS)
target_include_directories(rangesift PRIVATE ${PROJECT_SOURCE_DIR}/src ${CLI11_INCLUDE_DIR} ${TOMLPP_INCLUDE_DIR})
target_compile_definitions(rangesift PRIVATE RANGESIFT_VERSION="${PROJECT_VERSION}"
                           RANGESIFT_DEMO_CONFIG="${CMAKE_BINARY_DIR}/config/demo.toml"
                           RANGESIFT_WITH_IMGCODECS=$<BOOL:${RANGESIFT_WITH_IMGCODECS}>
                           RANGESIFT_WITH_ICEORYX=$<BOOL:${RANGESIFT_WITH_ICEORYX}>)
target_link_libraries(rangesift PRIVATE
  rangesift_daemon rangesift_dds rangesift_db rangesift_search rangesift_sift rangesift_segment rangesift_record rangesift_v4l2
  rangesift::opencv_imgproc rangesift_base rangesift_flags)
if(RANGESIFT_WITH_ARAVIS)
  target_link_libraries(rangesift PRIVATE rangesift_aravis)
  target_compile_definitions(rangesift PRIVATE RANGESIFT_WITH_ARAVIS=1)
endif()
if(RANGESIFT_WITH_IMGCODECS)
  target_sources(rangesift PRIVATE export_command.cpp)  # export / import (PNG)
  target_link_libraries(rangesift PRIVATE rangesift_record_images rangesift::opencv_imgcodecs)
endif()
install(TARGETS rangesift RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
if(RANGESIFT_WITH_ICEORYX)
  target_sources(rangesift PRIVATE record_command.cpp)  # record (from the daemon's taps)
  target_link_libraries(rangesift PRIVATE rangesift_tap)
  if(RANGESIFT_WITH_IMGCODECS)
    target_sources(rangesift PRIVATE monitor_command.cpp)  # monitor (annotated snapshots)
    target_link_libraries(rangesift PRIVATE rangesift::opencv_imgcodecs)
    if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
      # g++ 12 -O3 reports a false -Wrestrict inside std::string (GCC bug 105329) in this file.
      set_source_files_properties(monitor_command.cpp PROPERTIES COMPILE_OPTIONS "-Wno-restrict")
    endif()
  endif()
endif()
