# The `rangesift` CLI. Verb sources are listed here; each verb links the library of its concern.
add_executable(rangesift main.cpp commands.cpp build_info_command.cpp
  db_command.cpp match_command.cpp object_images.cpp)
target_include_directories(rangesift PRIVATE ${PROJECT_SOURCE_DIR}/src ${CLI11_INCLUDE_DIR})
target_compile_definitions(rangesift PRIVATE RANGESIFT_VERSION="${PROJECT_VERSION}")
target_link_libraries(rangesift PRIVATE rangesift_base rangesift_flags)
target_link_libraries(rangesift PRIVATE rangesift_db rangesift_search rangesift_sift)
target_include_directories(rangesift PRIVATE ${TOMLPP_INCLUDE_DIR})
if(RANGESIFT_WITH_IMGCODECS)
  target_compile_definitions(rangesift PRIVATE RANGESIFT_WITH_IMGCODECS=1)
  target_link_libraries(rangesift PRIVATE rangesift::opencv_imgcodecs rangesift::opencv_imgproc)
endif()
install(TARGETS rangesift RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
