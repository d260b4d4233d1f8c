# The virtual-CAN test (issue 8): SocketCAN on a real kernel CAN stack. run_vm_test.sh runs the
# suite natively when this machine's kernel has CAN and vcan, and otherwise boots Debian's kernel
# under qemu-system-x86_64 with an initramfs holding the suite. The suite is linked statically so
# the initramfs needs no libraries; a static binary cannot carry ASan/UBSan, so this directory
# builds without them (the same sources are sanitised in the hal_linux library's other users).
# The VM boots Debian's amd64 kernel around x86-64 test binaries, and the host suite below is this
# machine's SocketCAN without CAN: a cross tree registers nothing from here.
if(CMAKE_CROSSCOMPILING OR NOT CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  message(STATUS "tests/vm: cross or non-x86-64 build: no vcan VM test and no hal_socketcan_host")
  return()
endif()

# The backend's edges that need no CAN (failed opens, a closed bus, filters, the clock): an ordinary
# sanitised suite on this machine, defined before the sanitiser flags leave this directory.
cmpc_add_suite(hal_socketcan_host test_socketcan_host.cpp)
target_link_libraries(hal_socketcan_host PRIVATE cmpc::hal_linux)

get_property(vm_compile_options DIRECTORY PROPERTY COMPILE_OPTIONS)
list(FILTER vm_compile_options EXCLUDE REGEX "sanitize")
set_property(DIRECTORY PROPERTY COMPILE_OPTIONS ${vm_compile_options})
get_property(vm_link_options DIRECTORY PROPERTY LINK_OPTIONS)
list(FILTER vm_link_options EXCLUDE REGEX "sanitize")
set_property(DIRECTORY PROPERTY LINK_OPTIONS ${vm_link_options})

find_library(CMPC_CPPUTEST_STATIC NAMES libCppUTest.a)
if(NOT CMPC_CPPUTEST_STATIC)
  message(FATAL_ERROR "tests/vm: libCppUTest.a not found (Debian package cpputest)")
endif()

set(vm_hal_linux_dir ${PROJECT_SOURCE_DIR}/hal/linux)
add_executable(vm_socketcan_vcan test_socketcan_vcan.cpp ${PROJECT_SOURCE_DIR}/tests/test_main.cpp
               ${vm_hal_linux_dir}/src/socketcan_bus.cpp ${vm_hal_linux_dir}/src/can_link.cpp
               ${vm_hal_linux_dir}/src/linux_clock.cpp ${PROJECT_SOURCE_DIR}/hal/protocol/src/protocol_filters.cpp)
target_include_directories(vm_socketcan_vcan PRIVATE ${vm_hal_linux_dir}/include ${PROJECT_SOURCE_DIR}/hal/protocol/include
                           ${CPPUTEST_INCLUDE_DIRS})
find_package(Threads REQUIRED)
target_link_libraries(vm_socketcan_vcan PRIVATE cmpc::hal ${CMPC_CPPUTEST_STATIC} Threads::Threads)
target_link_options(vm_socketcan_vcan PRIVATE -static)

# Kernel package and extracted modules are cached here, keyed by the package name.
set(CMPC_VM_CACHE_DIR ${CMAKE_BINARY_DIR}/vm-cache CACHE PATH "Cache of the test VM's kernel and modules")
add_test(NAME vm_vcan_socketcan
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_vm_test.sh
                 --cache ${CMPC_VM_CACHE_DIR}
                 --work ${CMAKE_CURRENT_BINARY_DIR}/vm-work
                 --timeout 150
                 --test $<TARGET_FILE:vm_socketcan_vcan>)
# 77: the kernel package could not be fetched (one "vm-test: SKIP:" line): a skip, not a pass.
set_tests_properties(vm_vcan_socketcan PROPERTIES TIMEOUT 270 RESOURCE_LOCK cmpc_vm_cache SKIP_RETURN_CODE 77)

# ---- The host-side loop on vcan (issue 8): the firmware loop (cmpc-fw-lockstep, with the example
# robot config config/robot-nao.toml through cmpc-fw --print-config) and cmpc-plant as two
# processes on vcan0, candump recording, compared with cmpc-sil, decoded with the DBC, replayed.
# Registered once the firmware executables and the protocol's DBC exist in this tree.
set(CMPC_DBC_FILE "" CACHE FILEPATH "The protocol's DBC (default: the one committed under hal/)")
set(vm_dbc ${CMPC_DBC_FILE})
if(NOT vm_dbc)
  file(GLOB_RECURSE vm_dbc_found ${PROJECT_SOURCE_DIR}/hal/*.dbc)
  list(LENGTH vm_dbc_found vm_dbc_count)
  if(vm_dbc_count EQUAL 1)
    set(vm_dbc ${vm_dbc_found})
  endif()
endif()
set(vm_loop_missing "")
foreach(t cmpc-fw cmpc-fw-lockstep cmpc-plant cmpc-sil cmpc-replay)
  if(NOT TARGET ${t})
    list(APPEND vm_loop_missing ${t})
  endif()
endforeach()
if(NOT vm_dbc)
  list(APPEND vm_loop_missing "one DBC under hal/ (or -DCMPC_DBC_FILE)")
endif()
if(vm_loop_missing)
  message(STATUS "tests/vm: host-loop test vm_vcan_host_loop not registered; missing: ${vm_loop_missing}")
else()
  add_test(NAME vm_vcan_host_loop
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_host_loop_test.sh
                   --fw $<TARGET_FILE:cmpc-fw> --fw-lockstep $<TARGET_FILE:cmpc-fw-lockstep>
                   --plant $<TARGET_FILE:cmpc-plant> --fw-config ${PROJECT_SOURCE_DIR}/config/robot-nao.toml
                   --sil $<TARGET_FILE:cmpc-sil> --replay $<TARGET_FILE:cmpc-replay>
                   --config ${PROJECT_SOURCE_DIR}/config/paper.toml --dbc ${vm_dbc}
                   --cache ${CMPC_VM_CACHE_DIR} --work ${CMAKE_CURRENT_BINARY_DIR}/host-loop-work
                   --artifacts ${CMAKE_BINARY_DIR}/artifacts/host_loop --timeout 180)
  # After the SocketCAN test: the first VM test fills the kernel cache.
  set_tests_properties(vm_vcan_host_loop PROPERTIES TIMEOUT 280 DEPENDS vm_vcan_socketcan RESOURCE_LOCK cmpc_vm_cache
                       SKIP_RETURN_CODE 77)
  # The same rig with the gait from a planner (issue 18): cmpc-plant's planner node sends the turn
  # scenario's footsteps as plan messages on a second socket of vcan0, the firmware walks them
  # (gait.source = planner); besides the checks above, the planner's frames and the controller's
  # PlanStatus on the bus and the plant's plan.csv are cmpc-sil's (check_planner_log.py). 410 ticks,
  # the plain run's 130 and the turn's stop.
  add_test(NAME vm_vcan_host_loop_planner
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_host_loop_test.sh
                   --fw $<TARGET_FILE:cmpc-fw> --fw-lockstep $<TARGET_FILE:cmpc-fw-lockstep>
                   --plant $<TARGET_FILE:cmpc-plant> --fw-config ${PROJECT_SOURCE_DIR}/config/robot-nao.toml
                   --sil $<TARGET_FILE:cmpc-sil> --replay $<TARGET_FILE:cmpc-replay>
                   --config ${PROJECT_SOURCE_DIR}/config/paper.toml --dbc ${vm_dbc}
                   --set planner.scenario=turn --fw-set gait.source=planner
                   --cache ${CMPC_VM_CACHE_DIR} --work ${CMAKE_CURRENT_BINARY_DIR}/host-loop-planner-work
                   --artifacts ${CMAKE_BINARY_DIR}/artifacts/host_loop_planner --timeout 300)
  set_tests_properties(vm_vcan_host_loop_planner PROPERTIES TIMEOUT 420 DEPENDS vm_vcan_socketcan
                       RESOURCE_LOCK cmpc_vm_cache SKIP_RETURN_CODE 77)
endif()

# ---- The controller board (issue 21), in the release tree only (emulation is slow; the host-debug
# tree's sanitised binaries would check nothing more here).
# vm_can_controller: the same lock-step loop on two emulated Kvaser PCI cards (SJA1000s on one QEMU
# can-bus), configured with iproute2 as a board is: every frame crosses the sja1000 driver twice.
# vm_arm64_host_loop: the aarch64 cross builds of cmpc-fw-lockstep and cmpc-plant (preset
# aarch64-linux-tools, which scripts/run_tests.sh builds first) in lock-step on vcan inside
# qemu-system-aarch64 -M virt -cpu cortex-a53 with Debian's arm64 kernel; both equal cmpc-sil here.
if(NOT CMPC_SANITIZE AND NOT vm_loop_missing)
  add_test(NAME vm_can_controller
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_host_loop_test.sh --can-controllers 2
                   --fw $<TARGET_FILE:cmpc-fw> --fw-lockstep $<TARGET_FILE:cmpc-fw-lockstep>
                   --fw-config ${PROJECT_SOURCE_DIR}/config/robot-nao.toml --plant $<TARGET_FILE:cmpc-plant>
                   --sil $<TARGET_FILE:cmpc-sil> --replay $<TARGET_FILE:cmpc-replay>
                   --config ${PROJECT_SOURCE_DIR}/config/paper.toml --dbc ${vm_dbc}
                   --cache ${CMPC_VM_CACHE_DIR} --work ${CMAKE_CURRENT_BINARY_DIR}/can-controller-work
                   --artifacts ${CMAKE_BINARY_DIR}/artifacts/can_controller --timeout 180)
  set_tests_properties(vm_can_controller PROPERTIES TIMEOUT 280 DEPENDS vm_vcan_socketcan RESOURCE_LOCK cmpc_vm_cache
                       SKIP_RETURN_CODE 77)

  # The fault paths on the real driver: each a CTest test (one VM boot each).
  add_executable(vm_can_controller_suite test_can_controller.cpp ${PROJECT_SOURCE_DIR}/tests/test_main.cpp
                 ${vm_hal_linux_dir}/src/socketcan_bus.cpp ${vm_hal_linux_dir}/src/can_link.cpp
                 ${vm_hal_linux_dir}/src/linux_clock.cpp)
  target_include_directories(vm_can_controller_suite PRIVATE ${vm_hal_linux_dir}/include ${CPPUTEST_INCLUDE_DIRS})
  target_link_libraries(vm_can_controller_suite PRIVATE cmpc::hal ${CMPC_CPPUTEST_STATIC} Threads::Threads)
  target_link_options(vm_can_controller_suite PRIVATE -static)
  foreach(fault IN ITEMS "vm_can_queue_full;CanQueueFull" "vm_can_driver_state;CanDriverState")
    list(GET fault 0 name)
    list(GET fault 1 group)
    add_test(NAME ${name}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_vm_test.sh --cache ${CMPC_VM_CACHE_DIR}
                     --work ${CMAKE_CURRENT_BINARY_DIR}/${name}-work --timeout 150 --can-controllers 2
                     --test $<TARGET_FILE:vm_can_controller_suite> --test-args "-g ${group}")
    set_tests_properties(${name} PROPERTIES TIMEOUT 270 DEPENDS vm_vcan_socketcan RESOURCE_LOCK cmpc_vm_cache
                         SKIP_RETURN_CODE 77)
  endforeach()
  add_test(NAME vm_can_link_down
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_link_down_test.sh
                   --fw $<TARGET_FILE:cmpc-fw> --plant $<TARGET_FILE:cmpc-plant>
                   --config ${PROJECT_SOURCE_DIR}/config/paper.toml --fw-config ${PROJECT_SOURCE_DIR}/config/robot-nao.toml
                   --cache ${CMPC_VM_CACHE_DIR}
                   --work ${CMAKE_CURRENT_BINARY_DIR}/link-down-work
                   --artifacts ${CMAKE_BINARY_DIR}/artifacts/can_link_down --timeout 180)
  set_tests_properties(vm_can_link_down PROPERTIES TIMEOUT 280 DEPENDS vm_vcan_socketcan RESOURCE_LOCK cmpc_vm_cache
                       SKIP_RETURN_CODE 77)

  set(CMPC_AARCH64_TOOLS_DIR ${PROJECT_SOURCE_DIR}/build/aarch64-linux-tools CACHE PATH
      "Build tree of the aarch64-linux-tools preset (cmpc-fw-lockstep, cmpc-plant for the arm64 board VM)")
  add_test(NAME vm_arm64_host_loop
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_host_loop_test.sh --arch arm64
                   --fw $<TARGET_FILE:cmpc-fw> --fw-lockstep ${CMPC_AARCH64_TOOLS_DIR}/tools/sil/cmpc-fw-lockstep
                   --fw-config ${PROJECT_SOURCE_DIR}/config/robot-nao.toml
                   --plant ${CMPC_AARCH64_TOOLS_DIR}/tools/plant/cmpc-plant
                   --sil $<TARGET_FILE:cmpc-sil> --replay $<TARGET_FILE:cmpc-replay>
                   --config ${PROJECT_SOURCE_DIR}/config/paper.toml --dbc ${vm_dbc}
                   --cache ${CMPC_VM_CACHE_DIR} --work ${CMAKE_CURRENT_BINARY_DIR}/arm64-host-loop-work
                   --artifacts ${CMAKE_BINARY_DIR}/artifacts/arm64_host_loop --timeout 300)
  set_tests_properties(vm_arm64_host_loop PROPERTIES TIMEOUT 420 RESOURCE_LOCK cmpc_vm_cache SKIP_RETURN_CODE 77)
  # The board emulated whole: the aarch64 firmware on can0 of the arm64 VM's first Kvaser card, the
  # aarch64 plant on can1 of the second (the virt machine's PCIe host maps the cards' I/O BARs).
  add_test(NAME vm_arm64_board
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_host_loop_test.sh --arch arm64 --can-controllers 2
                   --fw $<TARGET_FILE:cmpc-fw> --fw-lockstep ${CMPC_AARCH64_TOOLS_DIR}/tools/sil/cmpc-fw-lockstep
                   --fw-config ${PROJECT_SOURCE_DIR}/config/robot-nao.toml
                   --plant ${CMPC_AARCH64_TOOLS_DIR}/tools/plant/cmpc-plant
                   --sil $<TARGET_FILE:cmpc-sil> --replay $<TARGET_FILE:cmpc-replay>
                   --config ${PROJECT_SOURCE_DIR}/config/paper.toml --dbc ${vm_dbc}
                   --cache ${CMPC_VM_CACHE_DIR} --work ${CMAKE_CURRENT_BINARY_DIR}/arm64-board-work
                   --artifacts ${CMAKE_BINARY_DIR}/artifacts/arm64_board --timeout 300)
  set_tests_properties(vm_arm64_board PROPERTIES TIMEOUT 420 DEPENDS vm_arm64_host_loop RESOURCE_LOCK cmpc_vm_cache
                       SKIP_RETURN_CODE 77)
endif()
