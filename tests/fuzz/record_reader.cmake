# The recording parser on arbitrary bytes (rangesift_record_format has no dependency beyond the C++ library).
if(TARGET rangesift_record_format)
  rangesift_fuzzer(record_reader SOURCES ${CMAKE_CURRENT_LIST_DIR}/record_reader_fuzz.cpp
                   LIBS rangesift_record_format CORPUS ${CMAKE_CURRENT_LIST_DIR}/corpus/record_reader)
  if(NOT RANGESIFT_FUZZ)
    # Regenerates the seed corpus from real recordings written by our writer.
    add_executable(make_record_seeds ${CMAKE_CURRENT_LIST_DIR}/make_record_seeds.cpp)
    target_link_libraries(make_record_seeds PRIVATE rangesift_record rangesift_flags)
  endif()
endif()
