# The virtual-CAN test (issue 8): SocketCAN on a real kernel CAN stack. run_vm_test.sh runs the
# suite natively when this machine's kernel has CAN and vcan, and otherwise boots Debian's kernel
# under qemu-system-x86_64 with an initramfs holding the suite. The suite is linked statically so
# the initramfs needs no libraries; a static binary cannot carry ASan/UBSan, so this directory
# builds without them (the same sources are sanitised in the hal_linux library's other users).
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
               ${vm_hal_linux_dir}/src/socketcan_bus.cpp ${vm_hal_linux_dir}/src/linux_clock.cpp)
target_include_directories(vm_socketcan_vcan PRIVATE ${vm_hal_linux_dir}/include ${CPPUTEST_INCLUDE_DIRS})
target_link_libraries(vm_socketcan_vcan PRIVATE cmpc::hal ${CMPC_CPPUTEST_STATIC})
target_link_options(vm_socketcan_vcan PRIVATE -static)

# Kernel package and extracted modules are cached here, keyed by the package name.
set(CMPC_VM_CACHE_DIR ${CMAKE_BINARY_DIR}/vm-cache CACHE PATH "Cache of the test VM's kernel and modules")
add_test(NAME vm_vcan_socketcan
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_vm_test.sh
                 --cache ${CMPC_VM_CACHE_DIR}
                 --work ${CMAKE_CURRENT_BINARY_DIR}/vm-work
                 --timeout 150
                 --test $<TARGET_FILE:vm_socketcan_vcan>)
set_tests_properties(vm_vcan_socketcan PROPERTIES TIMEOUT 270)
