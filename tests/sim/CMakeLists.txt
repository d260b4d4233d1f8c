# Suites of the simulator (tools/sim): one executable per behaviour, all on cmpc_sim_lib.
if(NOT TARGET cmpc_sim_lib)
  return()
endif()

function(cmpc_add_sim_suite name)
  cmpc_add_suite(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE cmpc_sim_lib)
endfunction()

cmpc_add_sim_suite(sim_plant_matches_lip_solution test_plant_matches_lip_solution.cpp)
cmpc_add_sim_suite(sim_splitmix64_reference test_splitmix64_reference.cpp)
cmpc_add_sim_suite(sim_scenario_profiles test_scenario_profiles.cpp)
cmpc_add_sim_suite(sim_margin_search test_margin_search.cpp)
cmpc_add_sim_suite(sim_config_errors test_config_errors.cpp)
target_compile_definitions(sim_config_errors PRIVATE CMPC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
cmpc_add_sim_suite(sim_undisturbed_walk_feasible test_undisturbed_walk_feasible.cpp)
cmpc_add_sim_suite(sim_runs_are_deterministic test_runs_are_deterministic.cpp)
cmpc_add_sim_suite(sim_initial_limit test_initial_limit.cpp)
cmpc_add_sim_suite(sim_sensitivity test_sensitivity.cpp)
cmpc_add_sim_suite(sim_report test_report.cpp)

# The command line: a configuration error is one line naming the key, with a non-zero exit.
if(TARGET cmpc-sim)
  function(cmpc_sim_cli_error name assignment regex)
    add_test(NAME sim_cli_config_error_${name}
             COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:cmpc-sim> -DARGS=--set=${assignment}
                     -DEXPECT=${regex} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/cli_error_${name}
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/expect_config_error.cmake)
  endfunction()
  cmpc_sim_cli_error(unknown_key "horizon.M=3" "config error: horizon.M: unknown key")
  cmpc_sim_cli_error(wrong_type "horizon.N=abc" "config error: horizon.N: expected an integer, got string")
  cmpc_sim_cli_error(out_of_range "model.l=-1" "config error: model.l: must be > 0, got -1")
  cmpc_sim_cli_error(unsupported_N "horizon.N=37" "config error: horizon.N: unsupported horizon.*20, 50, 100, 200")
endif()

# Issue 12's classes, one CTest test each: bad input gets one clear line and a documented exit
# code, and nothing is lost (tests/sim/cmpc_tools_cli_test.sh).
if(TARGET cmpc-sim AND TARGET cmpc-qp)
  foreach(cli_class grid_bounds int_range cost_limit output_atomic output_dir exit_codes vacuous size_caps)
    add_test(NAME tools_cli_${cli_class}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cmpc_tools_cli_test.sh $<TARGET_FILE:cmpc-sim>
                     $<TARGET_FILE:cmpc-qp> ${cli_class})
  endforeach()
endif()
cmpc_add_sim_suite(sim_atomic_output test_atomic_output.cpp)
cmpc_add_sim_suite(tools_checked_number test_checked_number.cpp)

# libFuzzer targets (built with clang by the script), run briefly: the config parser with --set,
# and the QP text reader with the structure recogniser.
foreach(fuzz_target config qp)
  add_test(NAME tools_fuzz_${fuzz_target}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz.sh ${PROJECT_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/fuzz ${fuzz_target} 20)
endforeach()
# The start policy (config [start], contract section 11.4).
cmpc_add_sim_suite(sim_start_policy test_start_policy.cpp)
# The planner node (tools/common planner_node.hpp, issue 18) against a stand-in controller.
cmpc_add_sim_suite(tools_planner_node test_planner_node.cpp)
target_link_libraries(tools_planner_node PRIVATE cmpc::planner cmpc_hal_memory)
