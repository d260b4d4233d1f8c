// Instructions per controller tick under callgrind: the paper's sine run (C1, N = 100, double, both
// axes), with instrumentation switched on for exactly one AxisController::tick() (assembly,
// closed-form feasibility, solve, fallback when needed) and the counts dumped after each, so every
// dump file holds one tick. Run as
//   valgrind --tool=callgrind --instr-atstart=no --callgrind-out-file=DIR/cg.%p cmpc-bench-callgrind
// and read the "summary:"/"totals:" line of each dump (scripts/bench.sh does). Outside valgrind the
// macros are no-ops and the program just runs the two sine runs.
#include <valgrind/callgrind.h>

#include <cstdio>
#include <memory>
#include <string>

#include "cmpc_qp/sine_run.hpp"

int main() {
  using namespace cmpc;
  constexpr int kN = 100;
  int ticks = 0;
  for (Axis axis : {Axis::X, Axis::Y}) {
    auto ctrl = std::make_unique<ContingencyAxisController<double, kN>>();
    const char* name = axis == Axis::X ? "x" : "y";
    const bool ok = qpio::run_sine<kN>(
        qpio::paper_sine(axis), *ctrl,
        [&](const qpio::SineTick& t, const CondensedQp<double, kN>&, const AxisTickOutput<double>& out) {
          CALLGRIND_STOP_INSTRUMENTATION;
          const std::string label = std::string("axis ") + name + " tick " + std::to_string(t.k) +
                                    " iterations " + std::to_string(out.solve.iterations);
          CALLGRIND_DUMP_STATS_AT(label.c_str());
          ++ticks;
        },
        [](std::int64_t) { CALLGRIND_START_INSTRUMENTATION; });
    if (!ok) {
      std::fprintf(stderr, "callgrind driver: the sine run failed on axis %s\n", name);
      return 1;
    }
  }
  std::printf("callgrind driver: %d ticks\n", ticks);
  return 0;
}
