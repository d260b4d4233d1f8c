# cmpc-sil and the host pieces cmpc-plant and cmpc-replay share: the host config (the simulator's
# loader plus firmware.* / plant.* keys, translated into the firmware's RobotConfig, or a firmware
# file through firmware/linux's reader), the plant node, the lock-step run, the replay; candump
# logs through tools/can's library (cmpc::candump). cmpc-fw-lockstep: the firmware's Linux loop
# behind the lock-step harness of the host-loop tests (dependencies: tools -> firmware).
find_package(CLI11 REQUIRED)
add_library(cmpc_sil_lib STATIC src/host_config.cpp src/plant_node.cpp src/sil_run.cpp src/replay.cpp src/bus_recorder.cpp)
target_include_directories(cmpc_sil_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cmpc_sil_lib PUBLIC cmpc::firmware cmpc::fw_linux cmpc_hal_memory cmpc_sim_lib cmpc::tools_common cmpc::planner
                      PRIVATE cmpc::candump)

add_executable(cmpc-sil src/sil_main.cpp)
target_link_libraries(cmpc-sil PRIVATE cmpc_sil_lib CLI11::CLI11)

add_executable(cmpc-fw-lockstep src/fw_lockstep_main.cpp)
target_include_directories(cmpc-fw-lockstep PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cmpc-fw-lockstep PRIVATE cmpc::fw_linux cmpc::hal_linux cmpc::tools_common CLI11::CLI11)
