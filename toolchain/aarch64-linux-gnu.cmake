# Debian's aarch64-linux-gnu cross compiler (g++-aarch64-linux-gnu): Raspberry Pi 4/5, Jetson class.
# Tests run under qemu-aarch64-static (see linux-cross-common.cmake).
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMPC_CROSS_TRIPLET aarch64-linux-gnu)
set(CMPC_CROSS_QEMU qemu-aarch64-static)
include(${CMAKE_CURRENT_LIST_DIR}/linux-cross-common.cmake)
