# Suites of the firmware loop (firmware/) and its host harness (tools/sil): one executable per
# behaviour. The SIL-based ones need the simulator's library.
cmpc_add_suite(firmware_scheduler test_scheduler.cpp)
target_link_libraries(firmware_scheduler PRIVATE cmpc::firmware cmpc_hal_memory)
cmpc_add_suite(firmware_fusion test_fusion.cpp)
target_link_libraries(firmware_fusion PRIVATE cmpc::firmware)
cmpc_add_suite(firmware_int_math test_int_math.cpp)
target_link_libraries(firmware_int_math PRIVATE cmpc::firmware)
cmpc_add_suite(firmware_loop_state test_loop_state.cpp)
target_link_libraries(firmware_loop_state PRIVATE cmpc::firmware)

# The firmware's configuration: the struct's checks, the Linux TOML reader and writer, the example
# robot file starting the loop on the in-memory bus.
if(TARGET cmpc_fw_linux)
  cmpc_add_suite(firmware_robot_config test_robot_config.cpp)
  target_link_libraries(firmware_robot_config PRIVATE cmpc::fw_linux cmpc_hal_memory)
  target_include_directories(firmware_robot_config PRIVATE ${PROJECT_SOURCE_DIR}/firmware/baremetal/boards/mps2)
  target_compile_definitions(firmware_robot_config PRIVATE CMPC_ROBOT_NAO_CONFIG="${PROJECT_SOURCE_DIR}/config/robot-nao.toml"
                             CMPC_TEST_TMP_DIR="${CMAKE_CURRENT_BINARY_DIR}")
  cmpc_add_suite(firmware_systemd_watchdog test_systemd_watchdog.cpp)
  target_link_libraries(firmware_systemd_watchdog PRIVATE cmpc::fw_linux)
  # --rt: SCHED_FIFO, mlockall and the prefaulted stack, or the warning where not permitted.
  cmpc_add_suite(firmware_realtime_plumbing test_realtime_plumbing.cpp)
  target_link_libraries(firmware_realtime_plumbing PRIVATE cmpc::fw_linux)
endif()

# The layering the issue's "done" states: firmware/ names nothing of the simulator, the SIL or the
# tools (test images with a plant live in tests/cross/baremetal).
# Host trees only: a cross tree's test list is its suite executables (scripts/cross_check.sh).
if(NOT CMAKE_CROSSCOMPILING)
  add_test(NAME firmware_includes_no_tools
           COMMAND sh -c "! grep -rn 'cmpc_sim\\|cmpc_sil\\|cmpc_tools' firmware/" WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
endif()

if(NOT TARGET cmpc_sil_lib)
  return()
endif()

function(cmpc_add_fw_suite name)
  cmpc_add_suite(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE cmpc_sil_lib)
  target_compile_definitions(${name} PRIVATE CMPC_PAPER_CONFIG="${PROJECT_SOURCE_DIR}/config/paper.toml")
endfunction()

cmpc_add_fw_suite(firmware_sil_matches_sim test_sil_matches_sim.cpp)
cmpc_add_fw_suite(firmware_degradations test_degradations.cpp)
cmpc_add_fw_suite(firmware_handshake test_handshake.cpp)
cmpc_add_fw_suite(firmware_safe_stop test_safe_stop.cpp)
cmpc_add_fw_suite(firmware_start_policy test_start_policy.cpp)
cmpc_add_fw_suite(firmware_loop_bus_health test_loop_bus_health.cpp)
cmpc_add_fw_suite(firmware_planner_gait test_planner_gait.cpp)
cmpc_add_fw_suite(firmware_timing_budget test_timing_budget.cpp)
# Counts every malloc of its process: one executable of its own, with tests/core's counter.
cmpc_add_fw_suite(firmware_loop_allocates_nothing test_loop_allocates_nothing.cpp ${PROJECT_SOURCE_DIR}/tests/core/allocation_counter.cpp)
target_include_directories(firmware_loop_allocates_nothing PRIVATE ${PROJECT_SOURCE_DIR}/tests/core)
cmpc_add_fw_suite(firmware_replay_reproduces_sil test_replay_reproduces_sil.cpp)
if(TARGET cmpc-sil AND TARGET cmpc-replay AND TARGET cmpc-sim)
  add_test(NAME firmware_sil_replay_cli
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sil_replay_cli_test.sh $<TARGET_FILE:cmpc-sil>
                   $<TARGET_FILE:cmpc-replay> $<TARGET_FILE:cmpc-sim> ${PROJECT_SOURCE_DIR}/config/paper.toml)
endif()
if(TARGET cmpc-sil AND TARGET cmpc-can)
  add_test(NAME firmware_can_monitor_cli
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/can_monitor_cli_test.sh $<TARGET_FILE:cmpc-sil>
                   $<TARGET_FILE:cmpc-can> ${PROJECT_SOURCE_DIR}/config/paper.toml)
  # The live view on a terminal (a pseudo-terminal): refreshed in place while frames come.
  add_test(NAME firmware_can_monitor_tty
           COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/can_monitor_tty_test.py $<TARGET_FILE:cmpc-sil>
                   $<TARGET_FILE:cmpc-can> ${PROJECT_SOURCE_DIR}/config/paper.toml)
endif()
if(TARGET cmpc-fw AND TARGET cmpc-plant AND TARGET cmpc-fw-lockstep)
  add_test(NAME firmware_fw_plant_cli
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fw_plant_cli_test.sh $<TARGET_FILE:cmpc-fw>
                   $<TARGET_FILE:cmpc-plant> ${PROJECT_SOURCE_DIR}/config/paper.toml
                   ${PROJECT_SOURCE_DIR}/config/robot-nao.toml $<TARGET_FILE:cmpc-fw-lockstep>)
  # cmpc-fw --config/--print-config as a user meets them: each required key left out of the file,
  # bad values, the round trip, and cmpc-sil --fw-config with the printed file.
  # docs/integration.md's commands, run (tests/firmware/integration_doc_test.sh).
  if(TARGET cmpc-can)
    add_test(NAME docs_integration_commands
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration_doc_test.sh ${PROJECT_SOURCE_DIR}/docs/integration.md
                     ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR})
  endif()
  # The CAN-side tools under careless and hostile input, one test per class (can_tools_cli_test.sh).
  if(TARGET cmpc-can AND TARGET cmpc-sil AND TARGET cmpc-replay)
    foreach(cls unbounded verdict failed_run output big_numbers exit_codes)
      add_test(NAME can_tools_cli_${cls}
               COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/can_tools_cli_test.sh ${cls} $<TARGET_FILE:cmpc-sil>
                       $<TARGET_FILE:cmpc-replay> $<TARGET_FILE:cmpc-can> $<TARGET_FILE:cmpc-plant> $<TARGET_FILE:cmpc-fw>
                       $<TARGET_FILE:cmpc-fw-lockstep> ${PROJECT_SOURCE_DIR}/config/paper.toml
                       ${PROJECT_SOURCE_DIR}/config/robot-nao.toml)
      set_tests_properties(can_tools_cli_${cls} PROPERTIES TIMEOUT 300)
    endforeach()
  endif()
  # cmpc-replay on mutated logs, seeded and bounded: every replay ends within its time limit with a
  # documented exit code and no sanitizer report (the sanitizer build runs fewer: each is slower).
  if(CMPC_SANITIZE)
    set(campaign_count 400)
  else()
    set(campaign_count 2000)
  endif()
  add_test(NAME replay_mutated_log_campaign
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/replay_mutation_campaign.py --sil $<TARGET_FILE:cmpc-sil>
                   --replay $<TARGET_FILE:cmpc-replay> --config ${PROJECT_SOURCE_DIR}/config/paper.toml
                   --count ${campaign_count} --seed 22 --timeout 20 --work ${CMAKE_CURRENT_BINARY_DIR}/replay_campaign)
  set_tests_properties(replay_mutated_log_campaign PROPERTIES TIMEOUT 600)
  # libFuzzer over cmpc-replay's whole path (log text -> reader -> receiver -> loop), built by clang
  # in the script (its first build compiles the firmware and simulator sources: minutes; ccache
  # keeps the objects), 30 s of fuzzing with a 10 s per-input and a 1 GB memory limit.
  add_test(NAME firmware_fuzz_replay
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/run_replay_fuzzer.sh ${PROJECT_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/fuzz_replay 30 $<TARGET_FILE:cmpc-sil>)
  set_tests_properties(firmware_fuzz_replay PROPERTIES TIMEOUT 1200)
  add_test(NAME firmware_fw_config_cli
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fw_config_cli_test.sh $<TARGET_FILE:cmpc-fw>
                   ${PROJECT_SOURCE_DIR}/config/robot-nao.toml $<TARGET_FILE:cmpc-sil> ${PROJECT_SOURCE_DIR}/config/paper.toml)
endif()

# The loop core for bare metal, when the cross compiler is installed (scripts/setup.sh lists it).
find_program(CMPC_ARM_NONE_EABI_GXX arm-none-eabi-g++)
if(CMPC_ARM_NONE_EABI_GXX)
  set(fw_bm_flags -std=c++17 -mcpu=cortex-m7 -mthumb -mfloat-abi=hard -mfpu=fpv5-d16 -O2 -fno-exceptions -fno-rtti
      -DEIGEN_NO_MALLOC -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion -Werror
      -I${PROJECT_SOURCE_DIR}/firmware/include -I${PROJECT_SOURCE_DIR}/core/include -I${PROJECT_SOURCE_DIR}/hal/include
      -I${PROJECT_SOURCE_DIR}/hal/protocol/include -isystem ${EIGEN3_INCLUDE_DIR})
  add_test(NAME firmware_loop_compiles_for_cortex_m7
           COMMAND ${CMAKE_COMMAND} -E chdir ${CMAKE_CURRENT_BINARY_DIR}
                   ${CMPC_ARM_NONE_EABI_GXX} ${fw_bm_flags} -c ${CMAKE_CURRENT_SOURCE_DIR}/baremetal_instantiation.cpp
                   -o fw_loop_cortex_m7.o)
  add_test(NAME firmware_fusion_compiles_for_cortex_m7
           COMMAND ${CMAKE_COMMAND} -E chdir ${CMAKE_CURRENT_BINARY_DIR}
                   ${CMPC_ARM_NONE_EABI_GXX} ${fw_bm_flags} -c ${PROJECT_SOURCE_DIR}/firmware/src/fusion.cpp
                   -o fw_fusion_cortex_m7.o)
endif()
