add_library(rangesift_config config.cpp toml_guard.cpp)
target_include_directories(rangesift_config PUBLIC ${PROJECT_SOURCE_DIR}/src PRIVATE ${TOMLPP_INCLUDE_DIR})
target_link_libraries(rangesift_config PUBLIC rangesift_base rangesift_camera PRIVATE rangesift_flags)
