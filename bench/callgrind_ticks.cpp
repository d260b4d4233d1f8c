// The flight tick itself (AxisControllerT::tick: assembly, closed-form feasibility, solve, the
// fallback when needed), N = 100, double, over closed-loop runs recorded by `cmpc-sim run`
// (bench/tick_replay.hpp). Built twice by bench/CMakeLists.txt: against the current core
// (cmpc-bench-ticks) and against the baseline solver of bench/baseline/ (cmpc-bench-ticks-baseline).
//   cmpc-bench-ticks CSV...            instructions: under
//       valgrind --tool=callgrind --instr-atstart=no --callgrind-out-file=DIR/cg.%p
//     instrumentation is on for exactly one tick() and the counts are dumped after each, so every
//     dump holds one tick, labelled "run NAME tick K iterations I" (scripts/bench.sh reads them).
//     Outside valgrind the macros are no-ops.
//   cmpc-bench-ticks --time R CSV...  wall time per tick, each the minimum of R repeats from a copy
//     of the controller as the run left it (warm: the controller's own warm start; cold: the copy
//     is reset(StartFrom::Cold) first, which with the paper's w_prev = 0 leaves the QP unchanged). One line per run:
//     "ticks: run NAME warm_median_us .. warm_p99_us .. warm_max_us .. cold_median_us .. cold_max_us ..".
// Exit: 0 done, 2 bad arguments or input, 1 a tick returned a Status other than Ok.
#include <valgrind/callgrind.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "tick_replay.hpp"

namespace {

using namespace cmpc;
constexpr int kN = 100;

double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  std::size_t rank = static_cast<std::size_t>(p * static_cast<double>(v.size()) + 0.999999);
  if (rank < 1) rank = 1;
  return v[std::min(rank, v.size()) - 1];
}

template <typename Ctrl>
int run(const bench::ReplayRun& r, int repeats) {
  auto ctrl = std::make_unique<Ctrl>();
  auto work = std::make_unique<Ctrl>();
  // configure() ends in reset(), which (current core) solves the undisturbed plan for tick 0's
  // warm start: its cost is dumped apart, as "run NAME configure".
  if (repeats == 0) CALLGRIND_START_INSTRUMENTATION;
  const Status configured = ctrl->configure(bench::paper_params<double>(r), GaitParams<double>{}, r.axis);
  if (repeats == 0) {
    CALLGRIND_STOP_INSTRUMENTATION;
    const std::string label = "run " + r.name + " configure";  // alive while the request reads it
    CALLGRIND_DUMP_STATS_AT(label.c_str());
  }
  if (configured != Status::Ok) {
    std::fprintf(stderr, "bench ticks: %s: configure failed\n", r.name.c_str());
    return 2;
  }
  std::vector<double> warm_us, cold_us;
  using Clock = std::chrono::steady_clock;
  for (const bench::ReplayTick& t : r.ticks) {
    const AxisMeasurement<double> m = bench::measurement<double>(t);
    AxisTickOutput<double> out;
    if (repeats > 0) {
      double best_warm = 1e300, best_cold = 1e300;
      for (int rep = 0; rep < repeats; ++rep) {
        *work = *ctrl;
        const auto t0 = Clock::now();
        const Status s = work->tick(t.k, m, out);
        const auto t1 = Clock::now();
        if (s != Status::Ok) return 1;
        best_warm = std::min(best_warm, std::chrono::duration<double, std::micro>(t1 - t0).count());
      }
      for (int rep = 0; rep < repeats; ++rep) {
        *work = *ctrl;
        work->reset(StartFrom::Cold);
        const auto t0 = Clock::now();
        const Status s = work->tick(t.k, m, out);
        const auto t1 = Clock::now();
        if (s != Status::Ok) return 1;
        best_cold = std::min(best_cold, std::chrono::duration<double, std::micro>(t1 - t0).count());
      }
      warm_us.push_back(best_warm);
      cold_us.push_back(best_cold);
      if (ctrl->tick(t.k, m, out) != Status::Ok) return 1;
    } else {
      CALLGRIND_START_INSTRUMENTATION;
      const Status s = ctrl->tick(t.k, m, out);
      CALLGRIND_STOP_INSTRUMENTATION;
      const std::string label = "run " + r.name + " tick " + std::to_string(t.k) + " iterations " +
                                std::to_string(out.solve.iterations);
      CALLGRIND_DUMP_STATS_AT(label.c_str());
      if (s != Status::Ok) return 1;
    }
  }
  if (repeats > 0)
    std::printf("ticks: run %s warm_median_us %.3f warm_p99_us %.3f warm_max_us %.3f cold_median_us %.3f "
                "cold_max_us %.3f\n",
                r.name.c_str(), percentile(warm_us, 0.5), percentile(warm_us, 0.99), percentile(warm_us, 1.0),
                percentile(cold_us, 0.5), percentile(cold_us, 1.0));
  else
    std::printf("ticks: run %s %zu ticks\n", r.name.c_str(), r.ticks.size());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  int repeats = 0;
  std::vector<std::string> files;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--time" && i + 1 < argc) {
      repeats = std::atoi(argv[++i]);
      if (repeats < 1 || repeats > 100000) {
        std::fprintf(stderr, "bench ticks: --time needs a repeat count in [1, 100000]\n");
        return 2;
      }
    } else {
      files.push_back(a);
    }
  }
  if (files.empty()) {
    std::fprintf(stderr, "usage: %s [--time REPEATS] RUN.csv...\n", argv[0]);
    return 2;
  }
  std::printf("sizeof: DualActiveSetSolver<double,100> %zu B, ContingencyAxisController<double,100> %zu B\n",
              sizeof(DualActiveSetSolver<double, kN>), sizeof(ContingencyAxisController<double, kN>));
  for (const std::string& f : files) {
    bench::ReplayRun r;
    std::string err;
    if (!bench::read_run(f, r, err)) {
      std::fprintf(stderr, "bench ticks: %s\n", err.c_str());
      return 2;
    }
    const int rc = r.c1 ? run<ContingencyAxisController<double, kN>>(r, repeats)
                        : run<RegularAxisController<double, kN>>(r, repeats);
    if (rc != 0) {
      std::fprintf(stderr, "bench ticks: %s: a tick failed\n", r.name.c_str());
      return rc;
    }
  }
  return 0;
}
