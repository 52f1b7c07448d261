cmake_minimum_required(VERSION 3.25)
project(rangesift VERSION 0.1.0 DESCRIPTION "Range-enhanced SIFT object recognition appliance" LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 23)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

include(GNUInstallDirs)
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)

option(RANGESIFT_WERROR "Treat warnings as errors" OFF)
option(RANGESIFT_TESTS "Build the tests" ON)
option(RANGESIFT_BENCH "Build the benchmarks" ON)
option(RANGESIFT_WITH_ARAVIS "Aravis (GigE Vision / USB3 Vision / ToF) camera driver" ON)
option(RANGESIFT_WITH_ICEORYX "iceoryx zero-copy taps" ON)
option(RANGESIFT_WITH_DDS "Cyclone DDS output (ROS 2 reach, off-robot workers)" ON)
option(RANGESIFT_WITH_IMGCODECS "Image-file reading for tools (OpenCV imgcodecs)" ON)
option(RANGESIFT_REFERENCES "Build test/benchmark references (OpenCV features2d SIFT, VLFeat)" ON)
option(RANGESIFT_FUZZ "Build libFuzzer targets (clang only; see tests/fuzz/)" OFF)
set(RANGESIFT_FUZZ_SECONDS 60 CACHE STRING "How long each fuzzer runs in CTest")
set(RANGESIFT_SANITIZE "" CACHE STRING "Sanitizers: '', 'address;undefined', 'thread', 'fuzzer'")

include(RangesiftWarnings)
include(RangesiftDependencies)

add_subdirectory(src)
add_subdirectory(drivers)

if(RANGESIFT_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(RANGESIFT_BENCH)
  add_subdirectory(bench)
endif()

include(RangesiftPackaging)
