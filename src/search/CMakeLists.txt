# Search: exact SIMD scan (runtime-dispatched kernels), hnswlib index for large databases, voting Searcher.
add_library(rangesift_search
  kernels.cpp kernels_hwy.cpp kernels_x86.cpp kernels_arm.cpp
  exact_index.cpp hnsw_index.cpp geometry.cpp options.cpp searcher.cpp)
target_include_directories(rangesift_search PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_include_directories(rangesift_search SYSTEM PRIVATE ${HNSWLIB_INCLUDE_DIR})
target_link_libraries(rangesift_search PUBLIC rangesift_db rangesift_base Threads::Threads
                      PRIVATE PkgConfig::HWY Eigen3::Eigen rangesift_flags)
