add_library(rangesift_ipc wake_signal.cpp arrival_anticipator.cpp)
target_include_directories(rangesift_ipc PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(rangesift_ipc PUBLIC rangesift_base PRIVATE rangesift_flags)
