# Fuzzing the recording reader. The parser is plain C++20 so that clang (whose libFuzzer g++ lacks) builds it even
# though clang 14 cannot compile the std::expected used elsewhere: the fuzz binary is built by a custom command
# with clang++ from the parser's sources only. `fuzz_record_reader_smoke` runs it for a bounded time.
add_executable(make_record_seeds make_record_seeds.cpp)
target_link_libraries(make_record_seeds PRIVATE rangesift_record rangesift_flags)

find_program(RANGESIFT_CLANGXX NAMES clang++ clang++-14)
if(RANGESIFT_CLANGXX AND TARGET rangesift_record_format)
  set(_src ${PROJECT_SOURCE_DIR}/src/record)
  set(_fuzz_defs -DRANGESIFT_WITH_ZSTD=0)
  set(_fuzz_libs "")
  if(ZSTD_FOUND)
    set(_fuzz_defs -DRANGESIFT_WITH_ZSTD=1)
    set(_fuzz_libs -lzstd)
  endif()
  set(_fuzz_bin ${CMAKE_CURRENT_BINARY_DIR}/record_reader_fuzzer)
  add_custom_command(
    OUTPUT ${_fuzz_bin}
    COMMAND ${RANGESIFT_CLANGXX} -std=c++20 -g -O1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all
            -DFUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION
            ${_fuzz_defs} -I${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR}/record_reader_fuzz.cpp
            ${_src}/parser.cpp ${_src}/codec.cpp ${_src}/crc32c.cpp ${_fuzz_libs} -o ${_fuzz_bin}
    DEPENDS record_reader_fuzz.cpp ${_src}/parser.cpp ${_src}/codec.cpp ${_src}/crc32c.cpp ${_src}/parser.hpp
            ${_src}/codec.hpp ${_src}/format.hpp ${_src}/bytes.hpp ${_src}/crc32c.hpp
    COMMENT "clang++ libFuzzer: record_reader_fuzzer")
  add_custom_target(fuzz_record_reader ALL DEPENDS ${_fuzz_bin})
  # Bounded run on a copy of the seed corpus (the committed corpus is never written to).
  add_test(NAME fuzz_record_reader_smoke
           COMMAND ${CMAKE_COMMAND} -E env ASAN_OPTIONS=detect_leaks=1
                   sh -c "rm -rf corpus && mkdir corpus && cp ${CMAKE_CURRENT_SOURCE_DIR}/corpus/record_reader/* corpus/ && ${_fuzz_bin} -max_total_time=20 -rss_limit_mb=1024 -max_len=65536 corpus"
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(fuzz_record_reader_smoke PROPERTIES LABELS "fuzz" TIMEOUT 120)
else()
  message(STATUS "rangesift: clang++ not found, fuzz_record_reader not built")
endif()
