# The `rangesift` CLI. Verb sources are listed here; each verb links the library of its concern.
add_executable(rangesift main.cpp commands.cpp build_info_command.cpp)
target_sources(rangesift PRIVATE config_command.cpp status_command.cpp listen_command.cpp demo_command.cpp)
target_link_libraries(rangesift PRIVATE rangesift_daemon)
target_compile_definitions(rangesift PRIVATE RANGESIFT_DEMO_CONFIG="${CMAKE_BINARY_DIR}/config/demo.toml")
target_include_directories(rangesift PRIVATE ${PROJECT_SOURCE_DIR}/src ${CLI11_INCLUDE_DIR})
target_compile_definitions(rangesift PRIVATE RANGESIFT_VERSION="${PROJECT_VERSION}")
target_link_libraries(rangesift PRIVATE rangesift_base rangesift_flags)
install(TARGETS rangesift RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
