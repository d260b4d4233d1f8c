# Bare-metal firmware images (toolchain/arm-none-eabi.cmake, presets cortex-m7 and cortex-m4f).
# boards/<board>/ holds a board's port of hal/baremetal, its startup and linker script, its
# constexpr firmware configuration and its main: the product image, loop + port + configuration,
# no plant (the closed-loop test images with an embedded plant are tests: tests/cross/baremetal).
# Cortex-M7 runs the controller in double, Cortex-M4F in float (CMPC_BAREMETAL_CPU).
# scripts/cross_check.sh builds the board images, checks their size and stack budgets and that
# they link no heap, no exceptions and every port function (the port probe must fail to link).
if(NOT CMAKE_SYSTEM_NAME STREQUAL "Generic")
  return()
endif()

if(CMPC_BAREMETAL_CPU STREQUAL "cortex-m4f")
  set(CMPC_BM_REAL float)
else()
  set(CMPC_BM_REAL double)
endif()
set(CMPC_MPS2_DIR ${CMAKE_CURRENT_SOURCE_DIR}/boards/mps2)
# The test images (tests/cross/baremetal) build with the same board files and precision.
set(CMPC_BM_REAL ${CMPC_BM_REAL} PARENT_SCOPE)
set(CMPC_MPS2_DIR ${CMPC_MPS2_DIR} PARENT_SCOPE)

# The libraries the images link get call graphs for the worst-case stack bound (this tree builds
# them for the images only). ccache restores objects and .su files but not .ci graphs: compiled
# directly.
foreach(t cmpc_firmware cmpc_hal_baremetal cmpc_can_protocol)
  target_compile_options(${t} PRIVATE -fstack-usage -fcallgraph-info=su)
  set_target_properties(${t} PROPERTIES CXX_COMPILER_LAUNCHER "")
endforeach()

# cmpc_mps2_image(<target> <sources>...): an MPS2 image with the board's startup and linker script.
function(cmpc_mps2_image target)
  add_executable(${target} ${ARGN} ${CMPC_MPS2_DIR}/startup.cpp ${CMPC_MPS2_DIR}/no_delete.cpp)
  set_target_properties(${target} PROPERTIES SUFFIX ".elf" LINK_DEPENDS ${CMPC_MPS2_DIR}/mps2.ld CXX_COMPILER_LAUNCHER "")
  target_include_directories(${target} PRIVATE ${CMPC_MPS2_DIR})
  target_compile_definitions(${target} PRIVATE CMPC_BM_REAL=${CMPC_BM_REAL})
  target_compile_options(${target} PRIVATE -fstack-usage -fcallgraph-info=su)
  target_link_options(${target} PRIVATE -T${CMPC_MPS2_DIR}/mps2.ld -Wl,-Map=${CMAKE_CURRENT_BINARY_DIR}/${target}.map
                      -Wl,--print-memory-usage)
  target_link_libraries(${target} PRIVATE cmpc::hal_baremetal m)
endfunction()

# The board image: the firmware loop, this board's port, its configuration (board_config.hpp).
cmpc_mps2_image(cmpc-board-mps2 ${CMPC_MPS2_DIR}/board_main.cpp ${CMPC_MPS2_DIR}/board_port.cpp)
target_link_libraries(cmpc-board-mps2 PRIVATE cmpc::firmware)

# The port probe: the same image without its port must fail to link, naming the port functions
# (hal/baremetal has no defaults that would hang or report a dead bus). Built on purpose by
# scripts/cross_check.sh only.
cmpc_mps2_image(cmpc-board-port-probe ${CMPC_MPS2_DIR}/board_main.cpp)
set_target_properties(cmpc-board-port-probe PROPERTIES EXCLUDE_FROM_ALL TRUE)
target_link_libraries(cmpc-board-port-probe PRIVATE cmpc::firmware)
