# Suites of the firmware loop (firmware/) and its host harness (tools/sil): one executable per
# behaviour. The SIL-based ones need the simulator's library.
cmpc_add_suite(firmware_scheduler test_scheduler.cpp)
target_link_libraries(firmware_scheduler PRIVATE cmpc::firmware cmpc_hal_memory)
cmpc_add_suite(firmware_fusion test_fusion.cpp)
target_link_libraries(firmware_fusion PRIVATE cmpc::firmware)
cmpc_add_suite(firmware_int_math test_int_math.cpp)
target_link_libraries(firmware_int_math PRIVATE cmpc::firmware)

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
cmpc_add_fw_suite(firmware_loop_bus_health test_loop_bus_health.cpp)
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
if(TARGET cmpc-fw AND TARGET cmpc-plant)
  add_test(NAME firmware_fw_plant_cli
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fw_plant_cli_test.sh $<TARGET_FILE:cmpc-fw>
                   $<TARGET_FILE:cmpc-plant> ${PROJECT_SOURCE_DIR}/config/paper.toml)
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
