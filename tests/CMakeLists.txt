include(GoogleTest)
# rangesift_test(NAME SOURCES... LIBS ... [LABELS ...]) — one gtest binary per module, tests discovered into CTest.
function(rangesift_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main rangesift_flags)
  target_compile_definitions(${name} PRIVATE RANGESIFT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             RANGESIFT_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
  if(NOT T_LABELS)
    set(T_LABELS unit)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${T_LABELS}")
endfunction()

# rangesift_fuzzer(NAME SOURCES ... LIBS ... CORPUS dir) — a libFuzzer target (LLVMFuzzerTestOneInput).
# In the `fuzz` preset (clang, RANGESIFT_FUZZ=ON) it is a real fuzzer run for RANGESIFT_FUZZ_SECONDS in CTest
# (label "fuzz"), writing new inputs under the build tree, never into the committed seed corpus. In every other
# build the same source is linked with a replay driver that runs the committed corpus as a unit test, so
# each crash found (and added to the corpus) stays a regression test.
add_custom_target(fuzzers)
function(rangesift_fuzzer name)
  cmake_parse_arguments(F "" "CORPUS" "SOURCES;LIBS" ${ARGN})
  if(RANGESIFT_FUZZ)
    add_executable(fuzz_${name} ${F_SOURCES})
    target_link_libraries(fuzz_${name} PRIVATE ${F_LIBS} rangesift_flags)
    target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    add_dependencies(fuzzers fuzz_${name})
    set(_work ${CMAKE_BINARY_DIR}/fuzz-corpus/${name})
    file(MAKE_DIRECTORY ${_work})
    # A fixed seed: a CI run from the committed corpus is repeatable (run the binary by hand for random seeds).
    add_test(NAME fuzz_${name}
             COMMAND fuzz_${name} -seed=1 -max_total_time=${RANGESIFT_FUZZ_SECONDS} -rss_limit_mb=2048 -timeout=10
                     ${_work} ${F_CORPUS})
    set_tests_properties(fuzz_${name} PROPERTIES LABELS fuzz)
  else()
    add_executable(replay_${name} ${F_SOURCES} ${PROJECT_SOURCE_DIR}/tests/fuzz/replay_main.cpp)
    target_link_libraries(replay_${name} PRIVATE ${F_LIBS} rangesift_flags)
    add_test(NAME replay_${name} COMMAND replay_${name} ${F_CORPUS})
    set_tests_properties(replay_${name} PROPERTIES LABELS unit)
  endif()
endfunction()

# Test-support programs used by the tests below (the delay line by test_dds_offload and bench_dds).
add_subdirectory(support/delay_line)

foreach(concern base ipc config sift fusion segment search db net dds daemon tap record tools drivers hil functional reliability fuzz)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${concern}/CMakeLists.txt)
    add_subdirectory(${concern})
  endif()
endforeach()
