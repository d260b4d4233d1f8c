# cmpc-sil and the host pieces cmpc-plant, cmpc-fw and cmpc-replay share: the host config (the
# simulator's loader plus firmware.* / plant.* keys), the plant node, the lock-step run, the replay;
# candump logs through tools/can's library (cmpc::candump).
find_package(CLI11 REQUIRED)
add_library(cmpc_sil_lib STATIC src/host_config.cpp src/plant_node.cpp src/sil_run.cpp src/replay.cpp src/bus_recorder.cpp)
target_include_directories(cmpc_sil_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cmpc_sil_lib PUBLIC cmpc::firmware cmpc_hal_memory cmpc_sim_lib cmpc::tools_common
                      PRIVATE cmpc::candump)

add_executable(cmpc-sil src/sil_main.cpp)
target_link_libraries(cmpc-sil PRIVATE cmpc_sil_lib CLI11::CLI11)
