# GenICam cameras (GigE Vision, USB3 Vision, in-process Fake) through Aravis 0.8.
if(NOT RANGESIFT_WITH_ARAVIS)
  return()
endif()
add_library(rangesift_aravis aravis_camera.cpp)
target_include_directories(rangesift_aravis PUBLIC ${PROJECT_SOURCE_DIR}/drivers ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(rangesift_aravis PUBLIC rangesift_camera PRIVATE PkgConfig::ARAVIS rangesift_flags)
