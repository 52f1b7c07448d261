# Search benchmark: our exact scan and hnsw index vs FAISS IndexFlatL2 (OpenBLAS) and OpenCV BFMatcher, one run.
if(NOT (TARGET rangesift::opencv_features2d AND TARGET rangesift::opencv_imgcodecs))
  message(STATUS "rangesift: bench_search needs OpenCV features2d + imgcodecs (references); skipped")
  return()
endif()
find_library(FAISS_LIBRARY faiss)
find_path(FAISS_INCLUDE_DIR faiss/IndexFlat.h)
find_package(OpenMP)
find_package(BLAS)
find_package(LAPACK)
add_executable(bench_search search_bench.cpp)
target_include_directories(bench_search PRIVATE ${PROJECT_SOURCE_DIR}/tests/search)
target_link_libraries(bench_search PRIVATE rangesift_search rangesift_db rangesift::opencv_features2d
                      rangesift::opencv_imgcodecs rangesift::opencv_imgproc rangesift::opencv_core ${CMAKE_DL_LIBS}
                      rangesift_flags)
target_compile_definitions(bench_search PRIVATE RANGESIFT_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data"
                                                BENCH_CACHE_DIR="${CMAKE_CURRENT_BINARY_DIR}/cache")
if(FAISS_LIBRARY AND FAISS_INCLUDE_DIR AND OpenMP_CXX_FOUND AND BLAS_FOUND AND LAPACK_FOUND)
  target_compile_definitions(bench_search PRIVATE RANGESIFT_WITH_FAISS=1)
  target_include_directories(bench_search SYSTEM PRIVATE ${FAISS_INCLUDE_DIR})
  target_link_libraries(bench_search PRIVATE ${FAISS_LIBRARY} ${LAPACK_LIBRARIES} ${BLAS_LIBRARIES} OpenMP::OpenMP_CXX)
else()
  message(STATUS "rangesift: FAISS not found, bench_search runs without it")
endif()
add_test(NAME bench_search_smoke COMMAND bench_search --smoke)
set_tests_properties(bench_search_smoke PROPERTIES LABELS bench-smoke
                     ENVIRONMENT "OPENBLAS_NUM_THREADS=1;OMP_NUM_THREADS=1")
