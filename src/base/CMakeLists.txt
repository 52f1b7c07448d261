add_library(rangesift_base
  clock.cpp
  error.cpp
  frame.cpp
  log.cpp
  perf_counter.cpp
  pool.cpp
  thread.cpp)
target_include_directories(rangesift_base PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(rangesift_base PUBLIC Threads::Threads PRIVATE rangesift_flags)
