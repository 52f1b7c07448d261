# Every dependency is a Debian 12 package; the README says why each one is here.
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)

# OpenCV core + imgproc (+ imgcodecs for tools). Found part by part, not through OpenCVConfig.cmake: Debian ships
# that file only in libopencv-dev, which cannot be installed for arm64 beside the amd64 one.
find_path(OPENCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
function(rangesift_opencv_part part)
  string(TOUPPER ${part} _up)
  find_library(OPENCV_${_up}_LIBRARY opencv_${part})
  if(OPENCV_${_up}_LIBRARY AND NOT TARGET rangesift::opencv_${part})
    add_library(rangesift::opencv_${part} UNKNOWN IMPORTED)
    set_target_properties(rangesift::opencv_${part} PROPERTIES IMPORTED_LOCATION ${OPENCV_${_up}_LIBRARY}
                          INTERFACE_INCLUDE_DIRECTORIES ${OPENCV_INCLUDE_DIR})
  endif()
endfunction()
foreach(_part core imgproc imgcodecs features2d calib3d)
  rangesift_opencv_part(${_part})
endforeach()
foreach(_req core imgproc)
  if(NOT TARGET rangesift::opencv_${_req})
    message(FATAL_ERROR "OpenCV ${_req} not found: install libopencv-${_req}-dev (image/install-build-deps.sh)")
  endif()
endforeach()
if(RANGESIFT_WITH_IMGCODECS AND NOT TARGET rangesift::opencv_imgcodecs)
  message(STATUS "rangesift: OpenCV imgcodecs not found, image-file tools disabled")
  set(RANGESIFT_WITH_IMGCODECS OFF CACHE BOOL "" FORCE)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)

# Google Highway: portable SIMD with runtime dispatch (x86 AVX2/AVX-512, ARM NEON/SVE).
pkg_check_modules(HWY REQUIRED IMPORTED_TARGET libhwy)

pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
pkg_check_modules(LIBUSB REQUIRED IMPORTED_TARGET libusb-1.0)

find_path(TOMLPP_INCLUDE_DIR toml++/toml.h REQUIRED)
find_path(CLI11_INCLUDE_DIR CLI/CLI.hpp REQUIRED)
find_path(HNSWLIB_INCLUDE_DIR hnswlib/hnswlib.h)

if(RANGESIFT_WITH_ARAVIS)
  pkg_check_modules(ARAVIS IMPORTED_TARGET aravis-0.8)
  if(NOT ARAVIS_FOUND)
    message(WARNING "rangesift: Aravis 0.8 not found (libaravis-dev): the Aravis driver is disabled")
    set(RANGESIFT_WITH_ARAVIS OFF CACHE BOOL "" FORCE)
  endif()
endif()

if(RANGESIFT_WITH_ICEORYX)
  find_package(iceoryx_posh CONFIG QUIET)
  find_package(iceoryx_hoofs CONFIG QUIET)
  if(NOT iceoryx_posh_FOUND)
    message(WARNING "rangesift: iceoryx 2.0 not found (libiceoryx-posh-dev): taps are disabled")
    set(RANGESIFT_WITH_ICEORYX OFF CACHE BOOL "" FORCE)
  endif()
endif()

if(RANGESIFT_WITH_DDS)
  # Cyclone DDS 0.10 (cyclonedds-dev) and its IDL compiler idlc (cyclonedds-tools): the DDS/ROS 2 output.
  find_package(CycloneDDS 0.10 CONFIG QUIET)
  find_program(RANGESIFT_IDLC idlc NO_CMAKE_FIND_ROOT_PATH)
  if(NOT CycloneDDS_FOUND OR NOT RANGESIFT_IDLC)
    message(WARNING "rangesift: Cyclone DDS 0.10 or idlc not found (cyclonedds-dev, cyclonedds-tools): DDS is disabled")
    set(RANGESIFT_WITH_DDS OFF CACHE BOOL "" FORCE)
  endif()
endif()

if(RANGESIFT_TESTS)
  find_package(GTest REQUIRED)
endif()
if(RANGESIFT_BENCH)
  find_package(benchmark QUIET)
  if(NOT benchmark_FOUND)
    message(STATUS "rangesift: Google Benchmark not found, micro-benchmarks disabled")
  endif()
endif()

if(RANGESIFT_REFERENCES)
  pkg_check_modules(VLFEAT IMPORTED_TARGET vlfeat)
  if(NOT VLFEAT_FOUND)
    find_library(VLFEAT_LIBRARY vl)
    find_path(VLFEAT_INCLUDE_DIR vl/sift.h)
  endif()
endif()

message(STATUS "rangesift: aravis=${RANGESIFT_WITH_ARAVIS} iceoryx=${RANGESIFT_WITH_ICEORYX} "
               "imgcodecs=${RANGESIFT_WITH_IMGCODECS} dds=${RANGESIFT_WITH_DDS} references=${RANGESIFT_REFERENCES}")
