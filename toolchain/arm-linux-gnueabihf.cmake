# Debian's arm-linux-gnueabihf cross compiler (g++-arm-linux-gnueabihf): 32-bit ARMv7 boards with a
# VFP/NEON unit. Tests run under qemu-arm-static (see linux-cross-common.cmake).
set(CMAKE_SYSTEM_PROCESSOR arm)
set(CMPC_CROSS_TRIPLET arm-linux-gnueabihf)
set(CMPC_CROSS_QEMU qemu-arm-static)
include(${CMAKE_CURRENT_LIST_DIR}/linux-cross-common.cmake)
