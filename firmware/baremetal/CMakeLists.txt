# The bare-metal image for the MPS2 boards under qemu-system-arm (toolchain/arm-none-eabi.cmake):
# cmpc-bm.elf, the closed loop of core's controllers against the simulator's plant, with its own
# startup, linker script and semihosting output. Cortex-M7 runs the controller in double,
# Cortex-M4F in float (CMPC_BAREMETAL_CPU). Checked by scripts/cross_check.sh.
if(NOT CMAKE_SYSTEM_NAME STREQUAL "Generic")
  return()
endif()

add_executable(cmpc-bm src/main.cpp src/startup.cpp src/semihosting.cpp src/systick_calibration.cpp)
set_target_properties(cmpc-bm PROPERTIES SUFFIX ".elf")
# The heap guard's proof: the same startup and linker script with a main that calls malloc, which
# must fail to link (undefined _sbrk). Built on purpose by scripts/cross_check.sh only.
add_executable(cmpc-bm-heap-probe EXCLUDE_FROM_ALL src/heap_probe.cpp src/startup.cpp src/semihosting.cpp)
target_include_directories(cmpc-bm-heap-probe PRIVATE include)
target_include_directories(cmpc-bm PRIVATE include
  # lip_plant.hpp only: the simulator's header-only RK4 plant, reused unchanged.
  ${PROJECT_SOURCE_DIR}/tools/sim/include)
target_link_libraries(cmpc-bm PRIVATE cmpc::core cmpc::tools_common)
if(CMPC_BAREMETAL_CPU STREQUAL "cortex-m4f")
  target_compile_definitions(cmpc-bm PRIVATE CMPC_BM_REAL=float)
else()
  target_compile_definitions(cmpc-bm PRIVATE CMPC_BM_REAL=double)
endif()
# Per-function stack sizes and the call graph (.su and .ci beside the objects): the worst-case
# stack is their longest path from Reset_Handler (scripts/baremetal_stack.py).
target_compile_options(cmpc-bm PRIVATE -fstack-usage -fcallgraph-info=su)
# ccache restores objects and .su files but not .ci graphs: compile the image's own sources directly.
set_target_properties(cmpc-bm PROPERTIES CXX_COMPILER_LAUNCHER "")
set(ld_script ${CMAKE_CURRENT_SOURCE_DIR}/mps2.ld)
target_link_options(cmpc-bm PRIVATE -T${ld_script} -Wl,-Map=${CMAKE_CURRENT_BINARY_DIR}/cmpc-bm.map
                    -Wl,--print-memory-usage)
set_target_properties(cmpc-bm PROPERTIES LINK_DEPENDS ${ld_script})
target_link_libraries(cmpc-bm PRIVATE m)
target_link_options(cmpc-bm-heap-probe PRIVATE -T${ld_script})

# The firmware image: the firmware loop + the bare-metal HAL + the protocol driving the on-target
# plant over a software CAN wire; its controllers in double on the Cortex-M7, float on the M4F.
if(TARGET cmpc::firmware AND TARGET cmpc::hal_baremetal)
  add_executable(cmpc-bm-loop src/loop_main.cpp src/loopback_port.cpp src/startup.cpp src/semihosting.cpp
                            src/systick_calibration.cpp src/no_delete.cpp)
  set_target_properties(cmpc-bm-loop PROPERTIES SUFFIX ".elf" LINK_DEPENDS ${ld_script})
  target_include_directories(cmpc-bm-loop PRIVATE include ${PROJECT_SOURCE_DIR}/tools/sim/include)
  target_link_libraries(cmpc-bm-loop PRIVATE cmpc::firmware cmpc::hal_baremetal cmpc::core cmpc::tools_common m)
  if(CMPC_BAREMETAL_CPU STREQUAL "cortex-m4f")
    target_compile_definitions(cmpc-bm-loop PRIVATE CMPC_BM_REAL=float)
  else()
    target_compile_definitions(cmpc-bm-loop PRIVATE CMPC_BM_REAL=double)
  endif()
  # The libraries it links get their call graphs too (this tree builds them for the image only).
  foreach(t cmpc-bm-loop cmpc_firmware cmpc_hal_baremetal cmpc_can_protocol)
    target_compile_options(${t} PRIVATE -fstack-usage -fcallgraph-info=su)
    set_target_properties(${t} PROPERTIES CXX_COMPILER_LAUNCHER "")
  endforeach()
  target_link_options(cmpc-bm-loop PRIVATE -T${ld_script} -Wl,-Map=${CMAKE_CURRENT_BINARY_DIR}/cmpc-bm-loop.map)
endif()
