# Cross build for 64-bit ARM Linux boards (Raspberry Pi 4/5, RK3588, Jetson) against Debian 12 multiarch:
# the arm64 -dev packages install beside the amd64 ones (image/install-build-deps.sh arm64).
# CPU tuning is not here: pass -DRANGESIFT_CPU=<file> naming one of toolchains/cpu/*.cmake.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)

set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)

# Debian multiarch: headers are shared in /usr/include, arm64 libraries live in /usr/lib/aarch64-linux-gnu.
# The "sysroot" is / ; find_* must look there for libraries and headers but run host programs.
set(CMAKE_FIND_ROOT_PATH /)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE BOTH)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)

# pkg-config must read the arm64 .pc files only.
set(ENV{PKG_CONFIG_LIBDIR} "/usr/lib/aarch64-linux-gnu/pkgconfig:/usr/share/pkgconfig")
set(ENV{PKG_CONFIG_PATH} "")

# Tests run under qemu user emulation. `-L /`: with the arm64 libc installed through multiarch, the
# dynamic loader finds it under /; `-L /usr/aarch64-linux-gnu` would mix two arm64 C libraries and hang.
find_program(QEMU_AARCH64 qemu-aarch64-static)
if(QEMU_AARCH64)
  set(CMAKE_CROSSCOMPILING_EMULATOR ${QEMU_AARCH64} -L /)
endif()

if(RANGESIFT_CPU)
  include(${CMAKE_CURRENT_LIST_DIR}/cpu/${RANGESIFT_CPU}.cmake)
endif()
