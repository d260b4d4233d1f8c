# Suites of DualActiveSetSolver (core/include/cmpc/dual_active_set_solver.hpp), one executable per
# behaviour, plus the independent dense reference they compare with.

# The dense reference: Eigen dynamic matrices, so it is built apart from cmpc::core (whose
# EIGEN_NO_MALLOC would forbid them) and its interface carries no Eigen type. It is compiled -O2 and
# without the sanitizers in every build: its cost is cubic per step, and ASan/UBSan slow its Eigen
# kernels ~25x, which would take the campaign far beyond its budget. The code under test (the
# solver, compiled into each suite) keeps the sanitizers.
add_library(cmpc_dense_reference STATIC reference/dense_reference.cpp)
target_include_directories(cmpc_dense_reference PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cmpc_dense_reference PRIVATE Eigen3::Eigen)
target_compile_options(cmpc_dense_reference PRIVATE -O2 -fno-sanitize=all)

# cmpc_add_solver_suite(<name> <sources>...): a suite that also sees the reference and cmpc_qp_io.
function(cmpc_add_solver_suite name)
  cmpc_add_suite(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE cmpc_dense_reference cmpc_qp_io)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
endfunction()

if(TARGET cmpc_qp_io)
  cmpc_add_solver_suite(solver_campaign_agrees_with_dense_reference test_campaign_agrees_with_dense_reference.cpp)
  # The reference allocates a few hundred KB per active-set step; ASan's default 256 MB quarantine
  # turns that into page faults that triple the campaign's time. The solver allocates nothing (its
  # own suite proves it), so a small quarantine loses no coverage of the code under test.
  set_tests_properties(solver_campaign_agrees_with_dense_reference PROPERTIES
    ENVIRONMENT "ASAN_OPTIONS=quarantine_size_mb=4")
else()
  message(STATUS "tools are off: the solver suites need cmpc_qp_io and are not built")
endif()

if(TARGET cmpc_qp_io)
  cmpc_add_solver_suite(solver_warm_and_cold_starts_agree test_warm_and_cold_starts_agree.cpp)
  cmpc_add_solver_suite(solver_degenerate_cases test_degenerate_cases.cpp)
  cmpc_add_solver_suite(solver_iteration_limit_and_invalid_problems test_iteration_limit_and_invalid_problems.cpp)
  cmpc_add_solver_suite(solver_float_solves_paper_instances test_float_solves_paper_instances.cpp)
  cmpc_add_solver_suite(solver_solve_never_allocates test_solve_never_allocates.cpp)
  # Every malloc-family call of this suite goes through its counting wrappers.
  target_link_options(solver_solve_never_allocates PRIVATE
    -Wl,--wrap=malloc,--wrap=calloc,--wrap=realloc,--wrap=aligned_alloc,--wrap=posix_memalign)
endif()

if(TARGET cmpc_qp_io)
  cmpc_add_solver_suite(solver_qp_text_format test_qp_text_format.cpp)
endif()

if(TARGET cmpc-qp)
  add_test(NAME solver_cmpc_qp_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cmpc_qp_cli_test.sh $<TARGET_FILE:cmpc-qp>)
endif()

if(TARGET cmpc_qp_io)
  cmpc_add_solver_suite(solver_dense_reference_is_right test_dense_reference_is_right.cpp)
endif()

if(TARGET cmpc_qp_io)
  # QP files of other tools: rows in any order and scale, full symmetric P (issue 12).
  cmpc_add_solver_suite(solver_qp_foreign_structure test_qp_foreign_structure.cpp)
endif()

# The closed-loop sequences come from the simulator's library (tools/sim).
if(TARGET cmpc_sim_lib)
  cmpc_add_solver_suite(solver_closed_loop_sequences_warm test_closed_loop_sequences_warm.cpp)
  target_link_libraries(solver_closed_loop_sequences_warm PRIVATE cmpc_sim_lib)
  target_compile_definitions(solver_closed_loop_sequences_warm PRIVATE CMPC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  if(CMPC_SANITIZE)  # the full campaign takes ~160 s under ASan/UBSan: dense checks on 1 QP in 10
    set_tests_properties(solver_closed_loop_sequences_warm PROPERTIES
      ENVIRONMENT "ASAN_OPTIONS=quarantine_size_mb=4;CMPC_SOLVER_SCALE=0.1")
  else()
    set_tests_properties(solver_closed_loop_sequences_warm PROPERTIES ENVIRONMENT "ASAN_OPTIONS=quarantine_size_mb=4")
  endif()
  cmpc_add_solver_suite(solver_float_controller_paper_runs test_float_controller_paper_runs.cpp)
  target_link_libraries(solver_float_controller_paper_runs PRIVATE cmpc_sim_lib)
  target_compile_definitions(solver_float_controller_paper_runs PRIVATE CMPC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
