# One folder per camera transport, behind the interface in drivers/camera/.
foreach(transport camera v4l2 aravis usb)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${transport}/CMakeLists.txt)
    add_subdirectory(${transport})
  endif()
endforeach()
