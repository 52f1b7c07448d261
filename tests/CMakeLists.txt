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

foreach(concern base ipc config sift fusion segment search db net daemon tap record tools drivers hil functional fuzz)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${concern}/CMakeLists.txt)
    add_subdirectory(${concern})
  endif()
endforeach()
