# Functional test: rangesiftd with two Aravis GigE Vision cameras (simulated, rendering the demo scene) inside a
# private network namespace; see aravis_daemon_test.sh.
if(RANGESIFT_WITH_ARAVIS AND TARGET rangesiftd)
  add_executable(gv_scene_camera gv_scene_camera.cpp)
  target_include_directories(gv_scene_camera PRIVATE ${CLI11_INCLUDE_DIR})
  target_link_libraries(gv_scene_camera PRIVATE rangesift_daemon rangesift_db PkgConfig::ARAVIS rangesift_flags)
endif()

if(TARGET gv_scene_camera)
  find_program(UNSHARE_EXECUTABLE unshare)
  if(UNSHARE_EXECUTABLE)
    add_test(NAME functional_aravis_daemon
             COMMAND ${UNSHARE_EXECUTABLE} -n bash ${CMAKE_CURRENT_SOURCE_DIR}/aravis_daemon_test.sh
                     $<TARGET_FILE:gv_scene_camera> $<TARGET_FILE:rangesiftd> $<TARGET_FILE:rangesift> ${PROJECT_SOURCE_DIR})
    set_tests_properties(functional_aravis_daemon PROPERTIES LABELS "functional;network" TIMEOUT 180)
  endif()
endif()
