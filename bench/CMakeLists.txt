# Benchmarks (Google Benchmark) and the callgrind driver of scripts/bench.sh. They need the host
# library of tools/qp (the built-in sine run and the QP file reader).
if(NOT TARGET cmpc_qp_io)
  message(STATUS "tools are off: benchmarks are not built")
  return()
endif()

add_executable(cmpc-bench-solver bench_solver.cpp)
target_link_libraries(cmpc-bench-solver PRIVATE cmpc_qp_io benchmark::benchmark)

# The flight tick over recorded runs (callgrind_ticks.cpp): instructions under callgrind and wall
# times, built against the current core and, beside it, against the baseline solver and controller
# of bench/baseline/ (copies of the headers before issue 13, found first on the include path), so
# that scripts/bench.sh shows before and after in one run. Core only: no library that instantiates
# the solver is linked, so the two definitions never meet in one program.
include(CheckIncludeFileCXX)
check_include_file_cxx(valgrind/callgrind.h CMPC_HAVE_CALLGRIND_H)
if(CMPC_HAVE_CALLGRIND_H)
  add_executable(cmpc-bench-ticks callgrind_ticks.cpp)
  target_link_libraries(cmpc-bench-ticks PRIVATE cmpc::core)
  # A footstep re-plan's instructions (issue 18): core and tools/common's header-only plant.
  add_executable(cmpc-bench-replan callgrind_replan.cpp)
  target_link_libraries(cmpc-bench-replan PRIVATE cmpc::core)
  target_include_directories(cmpc-bench-replan PRIVATE ${PROJECT_SOURCE_DIR}/tools/common/include)
  # Outside valgrind: both plans must be accepted, every tick Ok (what the counts would measure).
  add_test(NAME bench_replan_path COMMAND cmpc-bench-replan)
  add_executable(cmpc-bench-ticks-baseline callgrind_ticks.cpp)
  target_include_directories(cmpc-bench-ticks-baseline BEFORE PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/baseline)
  target_link_libraries(cmpc-bench-ticks-baseline PRIVATE cmpc::core)
else()
  message(STATUS "valgrind/callgrind.h not found: cmpc-bench-ticks is not built")
endif()
