# The .rsdb loader on arbitrary bytes: header, tables, counts and checksum must be refused cleanly.
add_library(rangesift_fuzz_db_target STATIC ${CMAKE_CURRENT_LIST_DIR}/db_loader_target.cpp)
target_link_libraries(rangesift_fuzz_db_target PUBLIC rangesift_db PRIVATE rangesift_flags)
rangesift_fuzzer(db_loader SOURCES ${CMAKE_CURRENT_LIST_DIR}/db_loader_fuzz.cpp LIBS rangesift_fuzz_db_target
                 CORPUS ${CMAKE_CURRENT_LIST_DIR}/corpus/db_loader)
if(NOT RANGESIFT_FUZZ)
  # Also checks that each seed is what its name says (valid seeds load, damaged ones are refused).
  rangesift_test(test_fuzz_replay SOURCES ${CMAKE_CURRENT_LIST_DIR}/db_loader_replay_test.cpp
                 LIBS rangesift_fuzz_db_target)
endif()
