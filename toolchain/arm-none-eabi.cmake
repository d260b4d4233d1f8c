# Debian's arm-none-eabi GCC with newlib-nano, for the bare-metal image (firmware/baremetal).
# CMPC_BAREMETAL_CPU selects the core: cortex-m7 (FPv5 double-precision FPU; the controller in
# double) or cortex-m4f (FPv4 single-precision FPU; the controller in float, double in libgcc).
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)
set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_CXX_COMPILER arm-none-eabi-g++)
# No startup files or syscalls to link a test program with: try-compile a static library instead.
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)

set(CMPC_BAREMETAL_CPU "cortex-m7" CACHE STRING "bare-metal core: cortex-m7 or cortex-m4f")
set_property(CACHE CMPC_BAREMETAL_CPU PROPERTY STRINGS cortex-m7 cortex-m4f)
if(CMPC_BAREMETAL_CPU STREQUAL "cortex-m7")
  set(cmpc_cpu_flags "-mcpu=cortex-m7 -mthumb -mfpu=fpv5-d16 -mfloat-abi=hard")
elseif(CMPC_BAREMETAL_CPU STREQUAL "cortex-m4f")
  set(cmpc_cpu_flags "-mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard")
else()
  message(FATAL_ERROR "CMPC_BAREMETAL_CPU must be cortex-m7 or cortex-m4f, got '${CMPC_BAREMETAL_CPU}'")
endif()

# No exceptions, no RTTI, no guard or atexit machinery, one section per function so that the linker
# drops what is unused; no FMA contraction, so double results stay comparable with the host's.
set(cmpc_common "${cmpc_cpu_flags} -ffunction-sections -fdata-sections -ffp-contract=off")
set(CMAKE_C_FLAGS_INIT "${cmpc_common}")
set(CMAKE_CXX_FLAGS_INIT
    "${cmpc_common} -fno-exceptions -fno-rtti -fno-threadsafe-statics -fno-use-cxa-atexit -fno-asynchronous-unwind-tables -fno-unwind-tables")
# newlib-nano for memcpy/memset and libm; no crt0, no nosys/rdimon syscalls: an unresolved
# _sbrk (heap) or any other syscall fails the link.
set(CMAKE_EXE_LINKER_FLAGS_INIT "${cmpc_cpu_flags} --specs=nano.specs -nostartfiles -Wl,--gc-sections")

set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
# Eigen is header-only: its CMake package and headers come from the host's /usr/share, /usr/include.
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE BOTH)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)

# Link through gcc, not g++: the image uses no libstdc++ code (headers only; Debian's
# libstdc++-arm-none-eabi-dev ships the headers), and g++ would add -lstdc++.
find_program(CMPC_ARM_NONE_EABI_GCC arm-none-eabi-gcc REQUIRED)
set(CMAKE_CXX_LINK_EXECUTABLE
    "${CMPC_ARM_NONE_EABI_GCC} <FLAGS> <CMAKE_CXX_LINK_FLAGS> <LINK_FLAGS> <OBJECTS> -o <TARGET> <LINK_LIBRARIES>")
