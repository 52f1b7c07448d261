# Fuser: pairs colour and range frames of two unsynchronised cameras (header-only template + stats formatting).
add_library(rangesift_fusion fuser.cpp)
target_include_directories(rangesift_fusion PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(rangesift_fusion PUBLIC rangesift_base PRIVATE rangesift_flags)
