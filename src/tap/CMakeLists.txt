# Taps: the TapSink interface (always; a no-op without iceoryx) and the iceoryx publishers/subscribers.
if(RANGESIFT_WITH_ICEORYX)
  # What the daemon and its publisher helper share: the shared-memory rings and the RouDi probes.
  add_library(rangesift_tap_shm STATIC shm_channel.cpp roudi.cpp)
  target_link_libraries(rangesift_tap_shm PUBLIC rangesift_base PRIVATE rangesift_config iceoryx_posh::iceoryx_posh
                                                                        rangesift_flags)
  target_include_directories(rangesift_tap_shm PUBLIC ${PROJECT_SOURCE_DIR}/src PRIVATE ${TOMLPP_INCLUDE_DIR})

  # The process that registers with RouDi and publishes for the daemon (a new one after each RouDi restart).
  add_executable(rangesift-tap-publisher publisher_main.cpp)
  target_link_libraries(rangesift-tap-publisher PRIVATE rangesift_tap_shm iceoryx_posh::iceoryx_posh rangesift_flags)
  install(TARGETS rangesift-tap-publisher RUNTIME DESTINATION ${CMAKE_INSTALL_LIBEXECDIR}/rangesift)

  add_library(rangesift_tap iceoryx_tap.cpp tap_subscriber.cpp)
  target_link_libraries(rangesift_tap PUBLIC rangesift_base rangesift_ipc rangesift_tap_shm
                        PRIVATE iceoryx_posh::iceoryx_posh rangesift_flags)
  target_include_directories(rangesift_tap PUBLIC ${PROJECT_SOURCE_DIR}/src PRIVATE ${TOMLPP_INCLUDE_DIR})
  # The daemon (sbin) and the CLI (bin) look for the helper relative to themselves first, so the package (prefix
  # /usr) finds it whatever CMAKE_INSTALL_PREFIX the build was configured with.
  file(RELATIVE_PATH _helper_relative ${CMAKE_INSTALL_FULL_SBINDIR}
       ${CMAKE_INSTALL_FULL_LIBEXECDIR}/rangesift/rangesift-tap-publisher)
  target_compile_definitions(rangesift_tap PUBLIC RANGESIFT_WITH_ICEORYX=1
    PRIVATE RANGESIFT_TAP_HELPER_INSTALLED="${CMAKE_INSTALL_FULL_LIBEXECDIR}/rangesift/rangesift-tap-publisher"
            RANGESIFT_TAP_HELPER_RELATIVE="${_helper_relative}"
            RANGESIFT_TAP_HELPER_BUILD="$<TARGET_FILE:rangesift-tap-publisher>"
            RANGESIFT_BINARY_DIR="${CMAKE_BINARY_DIR}")
  # Whatever links the taps can start the helper: build it with them.
  add_dependencies(rangesift_tap rangesift-tap-publisher)
else()
  add_library(rangesift_tap null_tap.cpp)
  target_link_libraries(rangesift_tap PUBLIC rangesift_base rangesift_ipc PRIVATE rangesift_flags)
  target_include_directories(rangesift_tap PUBLIC ${PROJECT_SOURCE_DIR}/src)
  target_compile_definitions(rangesift_tap PUBLIC RANGESIFT_WITH_ICEORYX=0)
endif()
if(RANGESIFT_WITH_ICEORYX AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # iceoryx 2.0's inline headers (cxx::expected, cxx::string) trip these g++ 12 flow warnings inside iceoryx code.
  set_source_files_properties(iceoryx_tap.cpp tap_subscriber.cpp roudi.cpp publisher_main.cpp PROPERTIES
                              COMPILE_OPTIONS "-Wno-null-dereference;-Wno-array-bounds;-Wno-stringop-overflow;-Wno-stringop-overread")
endif()
