# Shared part of the Debian cross toolchains (included by aarch64-linux-gnu.cmake and
# arm-linux-gnueabihf.cmake with CMPC_CROSS_TRIPLET and CMPC_CROSS_QEMU set).
#
# The machine has no binfmt handlers, so test binaries run only through qemu-user; CTest prepends
# CMAKE_CROSSCOMPILING_EMULATOR to every test command of a target built here.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_C_COMPILER ${CMPC_CROSS_TRIPLET}-gcc)
set(CMAKE_CXX_COMPILER ${CMPC_CROSS_TRIPLET}-g++)

find_program(CMPC_QEMU_USER ${CMPC_CROSS_QEMU} REQUIRED)
set(CMAKE_CROSSCOMPILING_EMULATOR ${CMPC_QEMU_USER} -L /usr/${CMPC_CROSS_TRIPLET})

# Programs come from the host; the target's libraries and headers from its sysroot and from Debian's
# multiarch directories (/usr/lib/<triplet>, where libcpputest-dev:<arch> installs). Eigen is
# header-only and is found in the host's /usr/share, hence BOTH for packages and includes.
set(CMAKE_FIND_ROOT_PATH /usr/${CMPC_CROSS_TRIPLET})
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY BOTH)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE BOTH)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)
set(CMAKE_LIBRARY_ARCHITECTURE ${CMPC_CROSS_TRIPLET})

# pkg-config must read the target's .pc files (cpputest.pc), never the host's.
set(ENV{PKG_CONFIG_LIBDIR} "/usr/lib/${CMPC_CROSS_TRIPLET}/pkgconfig:/usr/share/pkgconfig")
set(ENV{PKG_CONFIG_PATH} "")

# No fused multiply-add contraction: results stay bit-comparable with the host's x86-64 build.
set(CMAKE_C_FLAGS_INIT "-ffp-contract=off ${CMPC_CROSS_EXTRA_FLAGS}")
set(CMAKE_CXX_FLAGS_INIT "-ffp-contract=off ${CMPC_CROSS_EXTRA_FLAGS}")
