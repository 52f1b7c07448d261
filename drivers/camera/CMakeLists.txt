add_library(rangesift_camera camera.cpp control_protocol.cpp convert.cpp recovery_ladder.cpp timeouts.cpp timestamp_mapper.cpp)
target_include_directories(rangesift_camera PUBLIC ${PROJECT_SOURCE_DIR}/drivers ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(rangesift_camera PUBLIC rangesift_base
                      PRIVATE rangesift::opencv_imgproc rangesift::opencv_core rangesift_flags)

# The factory sits above the transports (they link rangesift_camera), so it is its own library.
add_library(rangesift_camera_factory factory.cpp)
target_link_libraries(rangesift_camera_factory PUBLIC rangesift_camera rangesift_v4l2 PRIVATE rangesift_flags)
if(RANGESIFT_WITH_ARAVIS)
  target_link_libraries(rangesift_camera_factory PUBLIC rangesift_aravis)
  target_compile_definitions(rangesift_camera_factory PRIVATE RANGESIFT_WITH_ARAVIS=1)
endif()
