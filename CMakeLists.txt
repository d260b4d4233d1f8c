cmake_minimum_required(VERSION 3.20)
project(cmpc_biped VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(CMPC_BUILD_TESTS "Build the CppUTest suites" ON)
option(CMPC_BUILD_TOOLS "Build the host tools (simulator, QP tool)" ON)
option(CMPC_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(CMPC_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
  if(CMPC_WERROR)
    add_compile_options(-Werror)
  endif()
  if(CMPC_SANITIZE)
    # float-cast-overflow: an out-of-range double -> integer conversion (not in GCC's "undefined").
    add_compile_options(-fsanitize=address,undefined,float-cast-overflow -fno-omit-frame-pointer -fno-sanitize-recover=all)
    add_link_options(-fsanitize=address,undefined,float-cast-overflow)
  endif()
endif()

# ccache, when present, makes rebuilds of the template-heavy tests cheap; it never changes output.
find_program(CMPC_CCACHE ccache)
if(CMPC_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CMPC_CCACHE})
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)

# Layers: core -> Eigen only; hal -> nothing of core; firmware/tools -> hal + core.
add_subdirectory(core)
add_subdirectory(hal)
add_subdirectory(tools/common)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/firmware/CMakeLists.txt)
  add_subdirectory(firmware)
endif()
# The bare-metal images (toolchain/arm-none-eabi.cmake, presets cortex-m7 and cortex-m4f): the
# board firmware (firmware/baremetal) and the closed-loop test images (tests/cross/baremetal).
if(CMAKE_SYSTEM_NAME STREQUAL "Generic")
  add_subdirectory(firmware/baremetal)
  add_subdirectory(tests/cross/baremetal)
endif()

if(CMPC_BUILD_TOOLS)
  add_subdirectory(tools)
elseif(CMAKE_CROSSCOMPILING AND CMPC_BUILD_TESTS AND NOT CMAKE_SYSTEM_NAME STREQUAL "Generic")
  # Cross Linux trees (toolchain/): no host tools, but the solver suites need tools/qp's QP library,
  # which is plain C++ on core and builds for the target.
  add_subdirectory(tools/qp)
endif()

if(CMPC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(CMPC_BUILD_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
    add_subdirectory(bench)
  else()
    message(STATUS "Google Benchmark or bench/ not found: benchmarks are not built")
  endif()
endif()
