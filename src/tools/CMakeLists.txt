# The `rangesift` CLI. Verb sources are listed here; each verb links the library of its concern.
add_executable(rangesift main.cpp commands.cpp build_info_command.cpp)
target_sources(rangesift PRIVATE config_command.cpp status_command.cpp listen_command.cpp demo_command.cpp)
target_link_libraries(rangesift PRIVATE rangesift_daemon)
target_compile_definitions(rangesift PRIVATE RANGESIFT_DEMO_CONFIG="${CMAKE_BINARY_DIR}/config/demo.toml")
add_executable(rangesift main.cpp commands.cpp build_info_command.cpp camera_command.cpp)
target_include_directories(rangesift PRIVATE ${PROJECT_SOURCE_DIR}/src ${CLI11_INCLUDE_DIR})
target_compile_definitions(rangesift PRIVATE RANGESIFT_VERSION="${PROJECT_VERSION}")
target_link_libraries(rangesift PRIVATE rangesift_base rangesift_flags)
target_link_libraries(rangesift PRIVATE rangesift_v4l2)  # camera list/set
target_include_directories(rangesift PRIVATE ${TOMLPP_INCLUDE_DIR})
if(RANGESIFT_WITH_ARAVIS)
  target_link_libraries(rangesift PRIVATE rangesift_aravis)
  target_compile_definitions(rangesift PRIVATE RANGESIFT_WITH_ARAVIS=1)
endif()
install(TARGETS rangesift RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# segment verb: range segmentation of one image pair (imgcodecs only when RANGESIFT_WITH_IMGCODECS).
target_sources(rangesift PRIVATE segment_command.cpp)
target_link_libraries(rangesift PRIVATE rangesift_segment $<$<BOOL:${RANGESIFT_WITH_IMGCODECS}>:rangesift::opencv_imgcodecs>)
# sift verb: our SIFT on one image (imgcodecs only when RANGESIFT_WITH_IMGCODECS, else PGM/PPM read by the verb).
target_sources(rangesift PRIVATE sift_command.cpp)
target_link_libraries(rangesift PRIVATE rangesift_sift rangesift::opencv_imgproc $<$<BOOL:${RANGESIFT_WITH_IMGCODECS}>:rangesift::opencv_imgcodecs>)
target_compile_definitions(rangesift PRIVATE RANGESIFT_WITH_IMGCODECS=$<BOOL:${RANGESIFT_WITH_IMGCODECS}>)
