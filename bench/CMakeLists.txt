# Benchmarks (Google Benchmark) and the callgrind driver of scripts/bench.sh. They need the host
# library of tools/qp (the built-in sine run and the QP file reader).
if(NOT TARGET cmpc_qp_io)
  message(STATUS "tools are off: benchmarks are not built")
  return()
endif()

add_executable(cmpc-bench-solver bench_solver.cpp)
target_link_libraries(cmpc-bench-solver PRIVATE cmpc_qp_io benchmark::benchmark)

# Instructions per tick under callgrind (valgrind/callgrind.h comes with Debian's valgrind).
include(CheckIncludeFileCXX)
check_include_file_cxx(valgrind/callgrind.h CMPC_HAVE_CALLGRIND_H)
if(CMPC_HAVE_CALLGRIND_H)
  add_executable(cmpc-bench-callgrind callgrind_ticks.cpp)
  target_link_libraries(cmpc-bench-callgrind PRIVATE cmpc_qp_io)
else()
  message(STATUS "valgrind/callgrind.h not found: cmpc-bench-callgrind is not built")
endif()
