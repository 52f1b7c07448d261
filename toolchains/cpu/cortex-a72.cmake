# Raspberry Pi 4 (BCM2711): ARMv8.0-A, NEON, no dot-product instructions.
set(CMAKE_C_FLAGS_INIT "-mcpu=cortex-a72")
set(CMAKE_CXX_FLAGS_INIT "-mcpu=cortex-a72")
