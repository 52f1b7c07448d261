add_library(rangesift_net protocol.cpp udp.cpp)
target_include_directories(rangesift_net PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(rangesift_net PUBLIC rangesift_base PRIVATE rangesift_flags)
