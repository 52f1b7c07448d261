# Taps: the TapSink interface (always; a no-op without iceoryx) and the iceoryx publishers/subscribers.
if(RANGESIFT_WITH_ICEORYX)
  add_library(rangesift_tap roudi.cpp iceoryx_tap.cpp tap_subscriber.cpp)
  target_link_libraries(rangesift_tap PUBLIC rangesift_base rangesift_ipc PRIVATE iceoryx_posh::iceoryx_posh
                        rangesift_flags)
  target_include_directories(rangesift_tap PUBLIC ${PROJECT_SOURCE_DIR}/src PRIVATE ${TOMLPP_INCLUDE_DIR})
  target_compile_definitions(rangesift_tap PUBLIC RANGESIFT_WITH_ICEORYX=1)
else()
  add_library(rangesift_tap null_tap.cpp)
  target_link_libraries(rangesift_tap PUBLIC rangesift_base rangesift_ipc PRIVATE rangesift_flags)
  target_include_directories(rangesift_tap PUBLIC ${PROJECT_SOURCE_DIR}/src)
  target_compile_definitions(rangesift_tap PUBLIC RANGESIFT_WITH_ICEORYX=0)
endif()
if(RANGESIFT_WITH_ICEORYX AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # iceoryx 2.0's inline headers (cxx::expected, cxx::string) trip these g++ 12 flow warnings inside iceoryx code.
  set_source_files_properties(iceoryx_tap.cpp tap_subscriber.cpp roudi.cpp PROPERTIES
                              COMPILE_OPTIONS "-Wno-null-dereference;-Wno-array-bounds;-Wno-stringop-overflow;-Wno-stringop-overread")
endif()
