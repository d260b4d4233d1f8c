# cmpc-fw: the loop on SocketCAN with CLOCK_MONOTONIC (hal/linux). Host code: it reads the
# simulator's config through tools/sil's loader; the loop itself (cmpc_firmware) knows no tools.
find_package(CLI11 REQUIRED)
add_executable(cmpc-fw cmpc_fw_main.cpp)
target_link_libraries(cmpc-fw PRIVATE cmpc::firmware cmpc::hal_linux cmpc_sil_lib CLI11::CLI11)
