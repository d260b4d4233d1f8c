# cmpc-sim: closed-loop simulator of core's controllers on the contract's scenarios (section 7, 9).
# The logic lives in cmpc_sim_lib so that tests/sim can drive it; main.cpp is only the CLI.
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)

add_library(cmpc_sim_lib STATIC
  src/closed_loop.cpp
  src/closed_loop_n20.cpp
  src/closed_loop_n50.cpp
  src/closed_loop_n100.cpp
  src/closed_loop_n200.cpp
  src/margins.cpp
  src/qp_dump.cpp
  src/report.cpp
  src/run_cost.cpp
  src/scenario_runner.cpp
  src/sensitivity.cpp
  src/sim_config.cpp
  src/start_policy.cpp
  src/start_study.cpp
  src/surface_motion.cpp
)
target_include_directories(cmpc_sim_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cmpc_sim_lib PUBLIC cmpc::core cmpc::tools_common Threads::Threads PRIVATE tomlplusplus::tomlplusplus)
# Where `cmpc-sim report` finds the plotting scripts unless --plots-dir says otherwise.
target_compile_definitions(cmpc_sim_lib PRIVATE CMPC_SIM_DEFAULT_PLOTS_DIR="${PROJECT_SOURCE_DIR}/scripts/plots")
# --dump-qp writes through tools/qp's text format (tools/CMakeLists.txt adds qp before sim).
target_link_libraries(cmpc_sim_lib PUBLIC cmpc_qp_io)

add_executable(cmpc-sim src/main.cpp)
target_link_libraries(cmpc-sim PRIVATE cmpc_sim_lib CLI11::CLI11)
