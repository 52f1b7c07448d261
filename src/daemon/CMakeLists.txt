# rangesiftd: threads, rings, pools, supervision; the synthetic source; the daemon executable.
add_library(rangesift_daemon pipeline.cpp stage_options.cpp camera_factory.cpp scene.cpp synthetic_camera.cpp notifier.cpp
                             watchdog.cpp status_server.cpp status_report.cpp daemon.cpp)
target_include_directories(rangesift_daemon PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(rangesift_daemon PUBLIC rangesift_base rangesift_ipc rangesift_config rangesift_net rangesift_camera
                      rangesift_db rangesift::opencv_core rangesift::opencv_imgproc
                      PRIVATE PkgConfig::SYSTEMD Threads::Threads rangesift_flags)
foreach(stage sift fusion segment search)
  if(TARGET rangesift_${stage})
    target_link_libraries(rangesift_daemon PUBLIC rangesift_${stage})
  elseif(EXISTS ${PROJECT_SOURCE_DIR}/build/stubs)
    target_include_directories(rangesift_daemon PUBLIC ${PROJECT_SOURCE_DIR}/build/stubs)  # LOCAL STUB, remove
  endif()
endforeach()

add_executable(rangesiftd main.cpp)
target_include_directories(rangesiftd PRIVATE ${CLI11_INCLUDE_DIR})
target_link_libraries(rangesiftd PRIVATE rangesift_daemon rangesift_flags)
install(TARGETS rangesiftd RUNTIME DESTINATION ${CMAKE_INSTALL_SBINDIR})
