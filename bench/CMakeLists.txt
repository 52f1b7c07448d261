# Benchmarks: never part of the unit-test time budget; CI runs each in a short smoke mode (label "bench-smoke").
foreach(concern ipc sift segment search daemon drivers tap record transport thesis target dds)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${concern}/CMakeLists.txt)
    add_subdirectory(${concern})
  endif()
endforeach()
