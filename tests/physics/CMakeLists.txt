# The physics check (tools/physics): built only when MuJoCo is found. Without it the suites are
# registered all the same and report "Not Run (Skipped)" with the reason, never a pass.
set(cmpc_physics_tests physics_stage1 physics_failure_criteria physics_biped_walk physics_cli physics_report)
if(NOT TARGET cmpc_physics_lib)
  foreach(t IN LISTS cmpc_physics_tests)
    add_test(NAME ${t} COMMAND sh -c "echo '${t}: skipped: cmpc-physics is not built in this tree (MuJoCo, libmujoco-dev, not found when CMake configured it, or CMPC_WITH_MUJOCO=OFF); scripts/setup.sh installs it'; exit 77")
    set_tests_properties(${t} PROPERTIES SKIP_RETURN_CODE 77)
  endforeach()
  return()
endif()

function(cmpc_add_physics_suite name)
  cmpc_add_suite(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE cmpc_physics_lib)
  target_compile_definitions(${name} PRIVATE CMPC_PAPER_CONFIG="${PROJECT_SOURCE_DIR}/config/paper.toml"
                                              CMPC_WALK_CONFIG="${PROJECT_SOURCE_DIR}/config/physics_walk.toml")
endfunction()

cmpc_add_physics_suite(physics_stage1 test_stage1_zmp_plant.cpp)
cmpc_add_physics_suite(physics_failure_criteria test_failure_criteria.cpp)
cmpc_add_physics_suite(physics_biped_walk test_biped_walk.cpp)
add_test(NAME physics_cli
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/physics_cli_test.sh $<TARGET_FILE:cmpc-physics>
                 $<TARGET_FILE:cmpc-replay> ${PROJECT_SOURCE_DIR}/config/paper.toml)
add_test(NAME physics_report
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/physics_report_test.sh $<TARGET_FILE:cmpc-physics> ${PROJECT_SOURCE_DIR})
