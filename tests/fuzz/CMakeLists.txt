# One <name>.cmake per fuzz target, each calling rangesift_fuzzer() (tests/CMakeLists.txt); seed corpora in
# corpus/<name>/. Kept as separate files so adding a fuzzer touches no shared file.
file(GLOB _fuzz_defs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(_def ${_fuzz_defs})
  include(${_def})
endforeach()
