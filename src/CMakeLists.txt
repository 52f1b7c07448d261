# One folder per concern; each folder builds one library named rangesift_<folder> (see its CMakeLists.txt).
# Order matters only for readability: CMake resolves target links lazily.
foreach(concern base ipc config sift fusion segment search db net dds daemon tap record tools)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${concern}/CMakeLists.txt)
    add_subdirectory(${concern})
  endif()
endforeach()
