# cmpc-replay: a candump log through the firmware controller offline (logic in tools/sil's library).
find_package(CLI11 REQUIRED)
add_executable(cmpc-replay src/replay_main.cpp)
target_link_libraries(cmpc-replay PRIVATE cmpc_sil_lib CLI11::CLI11)
