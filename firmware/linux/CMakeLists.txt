# firmware/linux: the firmware on a Linux board or host. cmpc_fw_linux is the configuration file
# (toml++), the real-time plumbing and the tick loop as a process; cmpc-fw wires it to SocketCAN and
# CLOCK_MONOTONIC (hal/linux). It links the firmware, core and hal only: nothing of tools/ (a CTest
# test, firmware_includes_no_tools, greps for it). The tools link cmpc_fw_linux to read a firmware
# file (cmpc-sil --fw-config) and to run the loop behind the lock-step harness (cmpc-fw-lockstep).
find_package(CLI11 REQUIRED)
find_package(tomlplusplus REQUIRED)
add_library(cmpc_fw_linux STATIC src/fw_config.cpp src/fw_realtime.cpp)
add_library(cmpc::fw_linux ALIAS cmpc_fw_linux)
target_include_directories(cmpc_fw_linux PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cmpc_fw_linux PUBLIC cmpc::firmware cmpc::hal PRIVATE tomlplusplus::tomlplusplus)

add_executable(cmpc-fw cmpc_fw_main.cpp)
target_link_libraries(cmpc-fw PRIVATE cmpc::fw_linux cmpc::hal_linux CLI11::CLI11)
