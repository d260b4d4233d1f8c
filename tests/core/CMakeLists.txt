# Suites that pin down the core's formulation: one executable per behaviour.
cmpc_add_suite(core_envelope_integral_matches_quadrature test_envelope_integral_matches_quadrature.cpp)
cmpc_add_suite(core_stability_weights_sum test_stability_weights_sum.cpp)
cmpc_add_suite(core_gait_plan_table test_gait_plan_table.cpp)
cmpc_add_suite(core_footstep_queue test_footstep_queue.cpp)
cmpc_add_suite(core_feasibility_matches_vertex_lp test_feasibility_matches_vertex_lp.cpp)
cmpc_add_suite(core_translation_invariance test_translation_invariance.cpp)
# Counts every malloc of its process: one executable of its own.
cmpc_add_suite(core_tick_allocates_nothing test_tick_allocates_nothing.cpp allocation_counter.cpp)
cmpc_add_suite(core_bad_parameters_rejected test_bad_parameters_rejected.cpp)

# n > N must not compile. The test passes only on the static_assert's own message, and the same
# file with n = N is part of the normal build, so a file broken some other way cannot pass.
add_executable(core_contingency_length_fits compile_fail_contingency_length.cpp)
target_compile_definitions(core_contingency_length_fits PRIVATE COUPLED=4)
target_link_libraries(core_contingency_length_fits PRIVATE cmpc::core)
add_executable(core_contingency_length_too_long EXCLUDE_FROM_ALL compile_fail_contingency_length.cpp)
target_compile_definitions(core_contingency_length_too_long PRIVATE COUPLED=5)
target_link_libraries(core_contingency_length_too_long PRIVATE cmpc::core)
add_test(NAME core_contingency_length_is_checked_at_compile_time
         COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target core_contingency_length_too_long)
set_tests_properties(core_contingency_length_is_checked_at_compile_time PROPERTIES
                     PASS_REGULAR_EXPRESSION "contingency length n must satisfy 1 <= n <= N")

# Suites that run the QP solver (core/include/cmpc/dual_active_set_solver.hpp).
cmpc_add_suite(core_translation_solution test_translation_solution.cpp)
cmpc_add_suite(core_controller_tick_allocates_nothing test_controller_tick_allocates_nothing.cpp allocation_counter.cpp)
cmpc_add_suite(core_tick_outcome_and_counters test_tick_outcome_and_counters.cpp)
cmpc_add_suite(core_tick0_starts_from_undisturbed_plan test_tick0_starts_from_undisturbed_plan.cpp)
# The start certificate (contract section 11) against core's own tick-0 check.
cmpc_add_suite(core_start_certificate_matches_brute_force test_start_certificate_matches_brute_force.cpp)
