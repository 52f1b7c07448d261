add_library(rangesift_camera camera.cpp)
target_include_directories(rangesift_camera PUBLIC ${PROJECT_SOURCE_DIR}/drivers ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(rangesift_camera PUBLIC rangesift_base PRIVATE rangesift_flags)
