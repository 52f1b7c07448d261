# One <name>.cmake per fuzz target, each calling rangesift_fuzzer() (tests/CMakeLists.txt); seed corpora in
# corpus/<name>/. Kept as separate files so adding a fuzzer touches no shared file.
file(GLOB _fuzz_defs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(_def ${_fuzz_defs})
  include(${_def})
endforeach()
# Fuzzing the .rsdb loader. The libFuzzer target needs Clang: configure with CMAKE_CXX_COMPILER=clang++ and either
# RANGESIFT_SANITIZE containing "fuzzer" or RANGESIFT_FUZZ=ON; CTest then runs it for a bounded time (label fuzz).
# The ordinary build replays the seed corpus through the same loader code (test_fuzz_replay).
option(RANGESIFT_FUZZ "Build the libFuzzer targets (Clang only)" OFF)
add_library(rangesift_fuzz_targets STATIC db_loader_target.cpp)
target_link_libraries(rangesift_fuzz_targets PUBLIC rangesift_db PRIVATE rangesift_flags)

rangesift_test(test_fuzz_replay SOURCES db_loader_replay_test.cpp LIBS rangesift_fuzz_targets)

if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang" AND (RANGESIFT_FUZZ OR RANGESIFT_SANITIZE MATCHES "fuzzer"))
  add_executable(fuzz_db_loader db_loader_fuzz.cpp)
  target_link_libraries(fuzz_db_loader PRIVATE rangesift_fuzz_targets rangesift_flags)
  if(NOT RANGESIFT_SANITIZE MATCHES "fuzzer")
    target_compile_options(fuzz_db_loader PRIVATE -fsanitize=fuzzer,address,undefined)
    target_link_options(fuzz_db_loader PRIVATE -fsanitize=fuzzer,address,undefined)
    target_compile_options(rangesift_fuzz_targets PRIVATE -fsanitize=fuzzer-no-link,address,undefined)
    target_compile_options(rangesift_db PRIVATE -fsanitize=fuzzer-no-link,address,undefined)
  endif()
  # New inputs go to the build tree; the committed seeds are read-only input.
  file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/corpus_db_loader)
  add_test(NAME fuzz_db_loader
           COMMAND fuzz_db_loader -max_total_time=60 -rss_limit_mb=1024 ${CMAKE_CURRENT_BINARY_DIR}/corpus_db_loader
                   ${CMAKE_CURRENT_SOURCE_DIR}/corpus/db_loader)
  set_tests_properties(fuzz_db_loader PROPERTIES LABELS fuzz TIMEOUT 120)
endif()
