# rangesiftd: threads, rings, pools, supervision; the synthetic source; the daemon executable.
add_library(rangesift_daemon pipeline.cpp stage_options.cpp camera_factory.cpp scene.cpp synthetic_camera.cpp notifier.cpp
                             watchdog.cpp status_server.cpp status_report.cpp daemon.cpp tap_bridge.cpp
                             camera_mailbox.cpp usb_wiring.cpp reload.cpp)
target_include_directories(rangesift_daemon PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(rangesift_daemon PUBLIC rangesift_base rangesift_ipc rangesift_config rangesift_net rangesift_camera
                      rangesift_db rangesift_record rangesift_tap rangesift_dds rangesift::opencv_core rangesift::opencv_imgproc
                      PRIVATE rangesift_camera_factory PkgConfig::SYSTEMD Threads::Threads rangesift_flags)
target_link_libraries(rangesift_daemon PUBLIC rangesift_sift rangesift_fusion rangesift_segment rangesift_search)
# Camera control: USB wiring (drivers/usb) and the SIGHUP diff of the TOML file (toml++).
target_link_libraries(rangesift_daemon PUBLIC rangesift_usb)
target_include_directories(rangesift_daemon PRIVATE ${TOMLPP_INCLUDE_DIR})

add_executable(rangesiftd main.cpp)
target_include_directories(rangesiftd PRIVATE ${CLI11_INCLUDE_DIR})
target_link_libraries(rangesiftd PRIVATE rangesift_daemon rangesift_flags)
install(TARGETS rangesiftd RUNTIME DESTINATION ${CMAKE_INSTALL_SBINDIR})

# The demo: config/demo.toml, its photographs and its databases (multi-octave and single-octave) in the build tree's
# config/ directory, so `rangesift demo` runs from a fresh build with no install step.
add_executable(rangesift_demo_db demo_db_main.cpp)
target_include_directories(rangesift_demo_db PRIVATE ${TOMLPP_INCLUDE_DIR})
target_link_libraries(rangesift_demo_db PRIVATE rangesift_daemon rangesift_flags)
set(_demo_src ${PROJECT_SOURCE_DIR}/config)
set(_demo_out ${CMAKE_BINARY_DIR}/config)
file(GLOB _demo_photos CONFIGURE_DEPENDS ${_demo_src}/demo/*.ppm)
set(_demo_copies ${_demo_out}/demo.toml ${_demo_out}/demo/objects.toml)
foreach(_p ${_demo_photos})
  get_filename_component(_n ${_p} NAME)
  list(APPEND _demo_copies ${_demo_out}/demo/${_n})
endforeach()
add_custom_command(OUTPUT ${_demo_copies}
                   COMMAND ${CMAKE_COMMAND} -E make_directory ${_demo_out}/demo
                   COMMAND ${CMAKE_COMMAND} -E copy ${_demo_src}/demo.toml ${_demo_out}/demo.toml
                   COMMAND ${CMAKE_COMMAND} -E copy ${_demo_src}/demo/objects.toml ${_demo_photos} ${_demo_out}/demo/
                   DEPENDS ${_demo_src}/demo.toml ${_demo_src}/demo/objects.toml ${_demo_photos}
                   COMMENT "demo configuration and photographs")
# The TSan build uses the small builder too: OpenCV's image reading goes through GDAL, whose own mutexes TSan reports
# as a lock-order inversion (inside libgdal, not ours), and the start/stop test only needs some database.
if(RANGESIFT_WITH_IMGCODECS AND NOT CMAKE_CROSSCOMPILING AND NOT "thread" IN_LIST RANGESIFT_SANITIZE)
  set(_db_all $<TARGET_FILE:rangesift> db build --manifest ${_demo_out}/demo/objects.toml --out ${_demo_out}/demo/objects.rsdb
              --octaves all --ref-distance 3000)
  set(_db_one $<TARGET_FILE:rangesift> db build --manifest ${_demo_out}/demo/objects.toml --out ${_demo_out}/demo/objects-1oct.rsdb
              --octaves 1 --ref-distance 4000)
  set(_db_tool rangesift)
else()
  # No image-file reading (cross build, TSan): the small PPM-reading builder. Named by target, so CMake runs it through
  # CMAKE_CROSSCOMPILING_EMULATOR (qemu) when cross-compiling.
  set(_db_all rangesift_demo_db ${_demo_out}/demo/objects.toml ${_demo_out}/demo/objects.rsdb 3000 0)
  set(_db_one rangesift_demo_db ${_demo_out}/demo/objects.toml ${_demo_out}/demo/objects-1oct.rsdb 4000 1)
  set(_db_tool rangesift_demo_db)
endif()
add_custom_command(OUTPUT ${_demo_out}/demo/objects.rsdb ${_demo_out}/demo/objects-1oct.rsdb
                   COMMAND ${_db_all}
                   COMMAND ${_db_one}
                   DEPENDS ${_demo_copies} ${_db_tool}
                   COMMENT "demo object databases (multi-octave at 3000 mm, single-octave at 4000 mm)")
add_custom_target(rangesift_demo ALL DEPENDS ${_demo_out}/demo/objects.rsdb ${_demo_out}/demo/objects-1oct.rsdb)
