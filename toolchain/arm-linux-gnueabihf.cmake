# Debian's arm-linux-gnueabihf cross compiler (g++-arm-linux-gnueabihf): 32-bit ARMv7 boards with a
# VFP/NEON unit. Tests run under qemu-arm-static (see linux-cross-common.cmake).
set(CMAKE_SYSTEM_PROCESSOR arm)
set(CMPC_CROSS_TRIPLET arm-linux-gnueabihf)
set(CMPC_CROSS_QEMU qemu-arm-static)
# GCC notes that the AAPCS passing of some std::vector internals changed in GCC 7.1: informational
# only (everything here is built by one compiler), silenced so that real warnings stand out.
set(CMPC_CROSS_EXTRA_FLAGS "-Wno-psabi")
include(${CMAKE_CURRENT_LIST_DIR}/linux-cross-common.cmake)
