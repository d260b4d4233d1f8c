# The bare-metal TEST images for the MPS2 boards under qemu-system-arm (not firmware: they embed
# the simulator's plant and scenarios from tools/common and print through semihosting). They build
# with the board's startup and linker script (firmware/baremetal/boards/mps2) and are run and
# compared with the host by scripts/cross_check.sh:
#   cmpc-bm.elf       core's controllers (C1, C2, both axes) against the plant, on target
#   cmpc-bm-loop.elf  the firmware loop on hal/baremetal over a software CAN wire to an on-target
#                     plant node, configured through the firmware's RobotConfig
# and cmpc-bm-heap-probe, which calls malloc and must fail to link (no heap in mps2.ld).
if(NOT CMAKE_SYSTEM_NAME STREQUAL "Generic")
  return()
endif()

set(bm_support semihosting.cpp systick_calibration.cpp)
cmpc_mps2_image(cmpc-bm core_image_main.cpp ${bm_support})
target_include_directories(cmpc-bm PRIVATE include)
target_link_libraries(cmpc-bm PRIVATE cmpc::core cmpc::tools_common)

cmpc_mps2_image(cmpc-bm-loop loop_image_main.cpp loopback_port.cpp ${bm_support})
target_include_directories(cmpc-bm-loop PRIVATE include)
target_link_libraries(cmpc-bm-loop PRIVATE cmpc::firmware cmpc::core cmpc::tools_common)

# The heap guard's proof: the same startup and linker script with a main that calls malloc, which
# must fail to link (undefined _sbrk). Built on purpose by scripts/cross_check.sh only.
cmpc_mps2_image(cmpc-bm-heap-probe heap_probe.cpp semihosting.cpp)
set_target_properties(cmpc-bm-heap-probe PROPERTIES EXCLUDE_FROM_ALL TRUE)
target_include_directories(cmpc-bm-heap-probe PRIVATE include)
