# Functional tests: rangesiftd and rangesift as subprocesses, real sockets on 127.0.0.1 and unix sockets.
rangesift_test(test_functional_daemon SOURCES daemon_test.cpp LIBS rangesift_daemon LABELS functional)
add_dependencies(test_functional_daemon rangesiftd rangesift rangesift_demo)
target_compile_definitions(test_functional_daemon PRIVATE
  RANGESIFTD_PATH="$<TARGET_FILE:rangesiftd>" RANGESIFT_CLI_PATH="$<TARGET_FILE:rangesift>"
  RANGESIFT_DEMO_CONFIG_PATH="${CMAKE_BINARY_DIR}/config/demo.toml"
  RANGESIFT_DECODER_PATH="${CMAKE_CURRENT_SOURCE_DIR}/decode_results.py")

# Multicast output through a named interface (lo) inside a private network namespace the test creates.
find_program(UNSHARE_EXECUTABLE unshare)
find_program(PYTHON3_EXECUTABLE python3)
if(UNSHARE_EXECUTABLE AND PYTHON3_EXECUTABLE)
  add_test(NAME functional_multicast_daemon
           COMMAND ${UNSHARE_EXECUTABLE} -n bash ${CMAKE_CURRENT_SOURCE_DIR}/multicast_daemon_test.sh
                   $<TARGET_FILE:rangesiftd> $<TARGET_FILE:rangesift> ${CMAKE_BINARY_DIR}/config/demo.toml
                   ${CMAKE_CURRENT_SOURCE_DIR}/decode_results.py)
  set_tests_properties(functional_multicast_daemon PROPERTIES LABELS "functional;network" TIMEOUT 120)
endif()

# Camera control: rangesiftd with Aravis' in-process Fake camera (no network) as its colour camera;
# `rangesift camera set/get`, bad requests, SIGHUP with runtime-settable and restart-only camera keys.
if(RANGESIFT_WITH_ARAVIS)
  rangesift_test(test_functional_camera_control SOURCES camera_control_test.cpp LIBS rangesift_daemon LABELS functional)
  add_dependencies(test_functional_camera_control rangesiftd rangesift rangesift_demo)
  target_compile_definitions(test_functional_camera_control PRIVATE
    RANGESIFTD_PATH="$<TARGET_FILE:rangesiftd>" RANGESIFT_CLI_PATH="$<TARGET_FILE:rangesift>"
    RANGESIFT_DEMO_CONFIG_PATH="${CMAKE_BINARY_DIR}/config/demo.toml")
endif()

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
                     $<TARGET_FILE:gv_scene_camera> $<TARGET_FILE:rangesiftd> $<TARGET_FILE:rangesift> ${PROJECT_SOURCE_DIR}
                     ${CMAKE_BINARY_DIR}/config/demo/objects.rsdb)
    # Serial: it measures a stall and its recovery against the watchdog limit, and a parallel run skews that.
    set_tests_properties(functional_aravis_daemon PROPERTIES LABELS "functional;network" TIMEOUT 180 RUN_SERIAL TRUE)
  endif()
endif()
