# Raspberry Pi 5 (BCM2712), RK3588 big cores: ARMv8.2-A with dot-product (SDOT/UDOT). Kernels that use them are
# still chosen at run time, so a binary built with this file also runs on an A55 little core.
set(CMAKE_C_FLAGS_INIT "-mcpu=cortex-a76")
set(CMAKE_CXX_FLAGS_INIT "-mcpu=cortex-a76")
