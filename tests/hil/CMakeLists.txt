# Hardware-in-the-loop tests: run on a board with cameras; exit 77 (skipped) where none is connected.
add_executable(hil_cameras hil_cameras.cpp)
target_include_directories(hil_cameras PRIVATE ${TOMLPP_INCLUDE_DIR})
target_link_libraries(hil_cameras PRIVATE rangesift_v4l2 rangesift_flags)
target_compile_definitions(hil_cameras PRIVATE RANGESIFT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(RANGESIFT_WITH_ARAVIS)
  target_link_libraries(hil_cameras PRIVATE rangesift_aravis)
  target_compile_definitions(hil_cameras PRIVATE RANGESIFT_WITH_ARAVIS=1)
endif()
add_test(NAME hil_cameras COMMAND hil_cameras ${CMAKE_CURRENT_SOURCE_DIR}/cameras.toml)
set_tests_properties(hil_cameras PROPERTIES LABELS hil SKIP_RETURN_CODE 77 TIMEOUT 120)

# USB port reset and hotplug on real devices ([[usb]] in cameras.toml); exit 77 where none is connected.
add_executable(hil_usb hil_usb.cpp)
target_include_directories(hil_usb PRIVATE ${TOMLPP_INCLUDE_DIR})
target_link_libraries(hil_usb PRIVATE rangesift_daemon rangesift_flags)
add_test(NAME hil_usb COMMAND hil_usb ${CMAKE_CURRENT_SOURCE_DIR}/cameras.toml)
set_tests_properties(hil_usb PROPERTIES LABELS hil SKIP_RETURN_CODE 77 TIMEOUT 120)
