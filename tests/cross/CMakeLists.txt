# Cross trees (aarch64/armhf Linux; toolchain/*.cmake): every suite runs under qemu-user through
# CMAKE_CROSSCOMPILING_EMULATOR. The host tools are off there (Debian's toml++ is an x86-64 .so);
# the top CMakeLists adds tools/qp alone, so the core and solver suites all run on the target.

# The bare-metal image's own %.17g against the C library's printf, on every tree that has one.
cmpc_add_suite(cross_g17_format_matches_printf test_g17_format_matches_printf.cpp)
target_include_directories(cross_g17_format_matches_printf PRIVATE ${PROJECT_SOURCE_DIR}/tests/cross/baremetal/include)

if(NOT CMAKE_CROSSCOMPILING)
  return()
endif()

# The tree really is the target's: a host binary slipping in would pass every suite unnoticed.
cmpc_add_suite(cross_runs_on_target_isa test_runs_on_target_isa.cpp)
