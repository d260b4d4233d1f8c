// Google Benchmark programs of the tick QP (core's ContingencyMpc assembly + DualActiveSetSolver).
//
//   BM_C1Tick<T, warm>   one C1 x-axis AxisControllerT::tick (the flight code: assembly + closed-form
//                        feasibility + solve, the fallback when needed) at N = 100, double and
//                        float, warm (the controller's own warm start) and cold (reset(StartFrom::Cold) before each
//                        tick), over the ticks of the paper's sine run; the counter per_tick
//                        is the mean time of one tick, iters the mean active-set changes per tick.
//   BM_FileSolve<T, warm> the same solves over the QPs of a file (CMPC_BENCH_QP_FILE, e.g. a
//                        `cmpc-sim --dump-qp` run with N <= 100); solve only, the file has no
//                        measurements to assemble from. Registered only when the variable is set.
//   BM_Scaling<N>        cold and warm solves of the sine run's QPs at N = 25, 50, 100, 200;
//                        per_iter = time / active-set changes, which must grow linearly in N.
// Built-in sequence: ContingencyAxisController<double, N> in closed loop with an RK4 LIP plant on
// the paper's sine scenario, x axis, a(t) = -0.04 sin(6.28 (t - 0.4)) for t >= 0.4 (sine_run.hpp).
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "cmpc/axis_controller.hpp"
#include "cmpc_qp/qp_text_format.hpp"
#include "cmpc_qp/sine_run.hpp"

namespace {

using namespace cmpc;
using namespace cmpc::qpio;

constexpr int kN = 100;

// The recorded ticks of the built-in run (measurements and the previous ZMP, in double).
const std::vector<SineTick>& sine_ticks() {
  static const std::vector<SineTick> ticks = [] {
    std::vector<SineTick> t;
    auto ctrl = std::make_unique<ContingencyAxisController<double, kN>>();
    run_sine<kN>(paper_sine(Axis::X), *ctrl,
                 [&](const SineTick& tick, const CondensedQp<double, kN>&, const AxisTickOutput<double>&) {
                   t.push_back(tick);
                 });
    return t;
  }();
  return ticks;
}

template <typename T, bool Warm>
void BM_C1Tick(benchmark::State& state) {
  const std::vector<SineTick>& ticks = sine_ticks();
  // The flight code path itself: AxisControllerT::tick (assembly, closed-form feasibility, solve,
  // the fallback when needed), fed the run's recorded measurements.
  auto ctrl = std::make_unique<ContingencyAxisController<T, kN>>();
  if (ctrl->configure(sine_params<T>(paper_sine(Axis::X)), GaitParams<T>{}, Axis::X) != Status::Ok) {
    state.SkipWithError("configure failed");
    return;
  }
  long iterations = 0, failures = 0;
  for (auto _ : state) {
    ctrl->reset(StartFrom::Cold);  // tick 0 again: the run starts cold
    for (const SineTick& t : ticks) {
      AxisMeasurement<T> m{static_cast<T>(t.m.com), static_cast<T>(t.m.com_vel), static_cast<T>(t.m.surface_acc)};
      // Cold: reset(StartFrom::Cold) forgets the warm start; with the paper's w_prev = 0 the QP is unchanged.
      if (!Warm) ctrl->reset(StartFrom::Cold);
      AxisTickOutput<T> out;
      if (ctrl->tick(t.k, m, out) != Status::Ok) ++failures;
      iterations += out.solve.iterations;
      benchmark::DoNotOptimize(out.zmp);
    }
  }
  const double n = static_cast<double>(ticks.size());
  state.counters["ticks"] = n;
  // Inverted rates are seconds per unit (the console shows them with an SI prefix, e.g. 11.0us).
  state.counters["per_tick"] = benchmark::Counter(n, benchmark::Counter::kIsIterationInvariantRate |
                                                         benchmark::Counter::kInvert);
  state.counters["iters"] = benchmark::Counter(static_cast<double>(iterations) / n,
                                               benchmark::Counter::kAvgIterations);
  if (failures) state.SkipWithError("a tick failed");
}
BENCHMARK_TEMPLATE(BM_C1Tick, double, true)->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(BM_C1Tick, double, false)->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(BM_C1Tick, float, true)->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(BM_C1Tick, float, false)->Unit(benchmark::kMicrosecond);

// QPs to solve in order: warm (Shifted along the sequence) or cold.
template <typename T, int N, bool Warm>
void solve_sequence(benchmark::State& state, const std::vector<std::unique_ptr<CondensedQp<T, N>>>& qps) {
  auto solver = std::make_unique<DualActiveSetSolver<T, N>>();
  long iterations = 0;
  for (auto _ : state) {
    bool previous_optimal = false;
    for (const auto& qp : qps) {
      const SolveResult<T> r = solver->solve(*qp, Warm && previous_optimal ? WarmStart::Shifted : WarmStart::Cold);
      previous_optimal = r.status == SolveStatus::Optimal && !qp->soft;
      iterations += r.iterations;
      benchmark::DoNotOptimize(r.objective);
    }
  }
  const double n = static_cast<double>(qps.size());
  state.counters["qps"] = n;
  state.counters["per_solve"] = benchmark::Counter(n, benchmark::Counter::kIsIterationInvariantRate |
                                                          benchmark::Counter::kInvert);
  state.counters["iters"] = benchmark::Counter(static_cast<double>(iterations) / n, benchmark::Counter::kAvgIterations);
  // Seconds per active-set change: the per-iteration cost, whose growth in N must be O(N).
  state.counters["per_iter"] = benchmark::Counter(static_cast<double>(iterations),
                                                  benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

template <int N>
const std::vector<std::unique_ptr<CondensedQp<double, N>>>& sine_qps() {
  static const auto qps = [] {
    std::vector<std::unique_ptr<CondensedQp<double, N>>> v;
    auto ctrl = std::make_unique<ContingencyAxisController<double, N>>();
    run_sine<N>(paper_sine(Axis::X), *ctrl,
                [&](const SineTick&, const CondensedQp<double, N>& qp, const AxisTickOutput<double>&) {
                  v.push_back(std::make_unique<CondensedQp<double, N>>(qp));
                });
    return v;
  }();
  return qps;
}

template <int N, bool Warm>
void BM_Scaling(benchmark::State& state) {
  solve_sequence<double, N, Warm>(state, sine_qps<N>());
}
BENCHMARK_TEMPLATE(BM_Scaling, 25, false)->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(BM_Scaling, 50, false)->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(BM_Scaling, 100, false)->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(BM_Scaling, 200, false)->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(BM_Scaling, 25, true)->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(BM_Scaling, 50, true)->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(BM_Scaling, 100, true)->Unit(benchmark::kMicrosecond);
BENCHMARK_TEMPLATE(BM_Scaling, 200, true)->Unit(benchmark::kMicrosecond);

// ---- a QP file ----------------------------------------------------------------------------------

template <typename T>
std::vector<std::unique_ptr<CondensedQp<T, kN>>>& file_qps() {
  static std::vector<std::unique_ptr<CondensedQp<T, kN>>> qps;
  return qps;
}

template <typename T, bool Warm>
void BM_FileSolve(benchmark::State& state) {
  solve_sequence<T, kN, Warm>(state, file_qps<T>());
}

// Reads CMPC_BENCH_QP_FILE into both precisions; false (with a message) when it cannot be used.
bool load_file(const char* path) {
  std::vector<SparseQp> sparse;
  std::string err;
  if (!read_qp_file(path, sparse, &err)) {
    std::fprintf(stderr, "bench: %s\n", err.c_str());
    return false;
  }
  for (const SparseQp& s : sparse) {
    CondensedDescription d;
    if (!recognise(s, d, &err)) {
      std::fprintf(stderr, "bench: %s:%d: not a CMPC QP: %s\n", path, s.line, err.c_str());
      return false;
    }
    file_qps<double>().push_back(std::make_unique<CondensedQp<double, kN>>());
    file_qps<float>().push_back(std::make_unique<CondensedQp<float, kN>>());
    if (!to_condensed(d, *file_qps<double>().back(), &err) || !to_condensed(d, *file_qps<float>().back(), &err)) {
      std::fprintf(stderr, "bench: %s:%d: %s\n", path, s.line, err.c_str());
      return false;
    }
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  if (const char* path = std::getenv("CMPC_BENCH_QP_FILE")) {
    if (!load_file(path)) return 2;
    benchmark::RegisterBenchmark("BM_FileSolve<double, warm>", BM_FileSolve<double, true>)->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark("BM_FileSolve<double, cold>", BM_FileSolve<double, false>)->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark("BM_FileSolve<float, warm>", BM_FileSolve<float, true>)->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark("BM_FileSolve<float, cold>", BM_FileSolve<float, false>)->Unit(benchmark::kMicrosecond);
  }
  // The memory budget (stderr, so that --benchmark_format=json on stdout stays valid).
  std::fprintf(stderr,
               "sizeof: DualActiveSetSolver<double,100> %zu B, <float,100> %zu B; "
               "ContingencyAxisController<double,100> %zu B, <float,100> %zu B\n",
               sizeof(DualActiveSetSolver<double, 100>), sizeof(DualActiveSetSolver<float, 100>),
               sizeof(ContingencyAxisController<double, 100>), sizeof(ContingencyAxisController<float, 100>));
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
