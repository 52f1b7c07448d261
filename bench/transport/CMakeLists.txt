# Thesis chapter 5: transports between pipeline components (threads over our ring, processes over iceoryx,
# TCP and UDP multicast on loopback), and the product's fused-stage answer.
add_executable(bench_transport main.cpp harness.cpp components.cpp board.cpp report.cpp shape.cpp ring_link.cpp socket_link.cpp)
target_include_directories(bench_transport PRIVATE ${PROJECT_SOURCE_DIR} ${CLI11_INCLUDE_DIR})
target_link_libraries(bench_transport PRIVATE rangesift_ipc rangesift_base rangesift::opencv_imgproc
                                              rangesift::opencv_core rangesift_flags)
if(RANGESIFT_WITH_ICEORYX)
  target_sources(bench_transport PRIVATE iox_link.cpp)
  # GCC 12 flags iceoryx 2.0's own inlined cxx::expected code (not ours) under -Wnull-dereference.
  set_source_files_properties(iox_link.cpp PROPERTIES COMPILE_OPTIONS -Wno-null-dereference)
  target_compile_definitions(bench_transport PRIVATE RANGESIFT_BENCH_ICEORYX)
  target_link_libraries(bench_transport PRIVATE iceoryx_posh::iceoryx_posh)
endif()
if(TARGET rangesift_sift AND TARGET rangesift_search AND RANGESIFT_WITH_IMGCODECS)
  # Experiment 4 also runs the product's real Sifter and exact search, not only the stand-in.
  target_compile_definitions(bench_transport PRIVATE RANGESIFT_BENCH_REAL_SIFT RANGESIFT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(bench_transport PRIVATE rangesift_sift rangesift_search rangesift::opencv_imgcodecs)
endif()
add_test(NAME bench_transport_smoke
         COMMAND bench_transport --smoke --experiment all --out ${CMAKE_CURRENT_BINARY_DIR}/smoke)
set_tests_properties(bench_transport_smoke PROPERTIES LABELS bench-smoke TIMEOUT 300)
