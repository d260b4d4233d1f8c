// Campaign over the closed-loop sequences of the paper's scenarios: the QPs (hard and fallback)
// that `cmpc-sim run` solves along the sine and random runs, both tails, C1 and C2, both axes,
// N in {20, 50, 100, 200}, re-solved in run order by one solver warm-started along the run (Shifted
// from the previous tick's optimum, fallbacks included), as the controller does.
// Every warm result is KKT-checked independently on the expanded problem (verify_solve's
// tolerances) and compared with a cold solve of the same QP (1e-9 m; soft QPs scaled as in
// verify_solve); the cold one goes against the dense reference for N <= 50 (its cubic cost makes
// N = 100, 200 too slow for a CTest budget; those cold points are KKT-checked instead).
// Iteration bound (stated and tested here): on these runs every solve, warm or cold, hard or soft,
// needs at most 2 N + 24 iterations (start-phase rounds plus Goldfarb-Idnani changes), well inside
// the default cap 4 V + 8 (V = 2N - n for C1, N for C2) that a firmware budget uses. Measured
// maxima per configuration are printed (at the time of writing: sine N = 100 warm 11 (hold) / 19
// (truncated) between hard ticks; the most, 131, on the random run at N = 200).
// Sanitizer builds: CMPC_SOLVER_SCALE < 1 keeps every run, every solve, the warm/cold comparison and
// the solver's own KKT report on every QP, but runs the dense reference and the independent dense
// KKT check on that fraction of the QPs only (tests/solver/CMakeLists.txt sets 0.1 for the
// sanitizer preset, where the full campaign takes ~160 s); the default is every QP.
#include <chrono>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "cmpc_sim/closed_loop.hpp"
#include "cmpc_sim/sim_config.hpp"
#include "solver_test_support.hpp"

// Last: CppUTest redefines `new` for its leak detector.
#include <CppUTest/TestHarness.h>
#include <CppUTest/MemoryLeakWarningPlugin.h>

using namespace solver_test;

namespace {

constexpr int kCap = 200;
int iteration_bound(int N) { return 2 * N + 24; }
using Solver = cmpc::DualActiveSetSolver<double, kCap>;
using Qp = CondensedQp<double, kCap>;

double env_scale() {
  const char* s = std::getenv("CMPC_SOLVER_SCALE");
  const double v = s ? std::strtod(s, nullptr) : 1.0;
  return v > 0.0 && v <= 1.0 ? v : 1.0;
}

}  // namespace

TEST_GROUP(ClosedLoopSequences) {
  // The simulator is host code (std::function, vectors, statics) that CppUTest's per-test leak
  // accounting misreads; the debug preset's LeakSanitizer checks the whole process instead.
  void setup() override { MemoryLeakWarningPlugin::saveAndDisableNewDeleteOverloads(); }
  void teardown() override { MemoryLeakWarningPlugin::restoreNewDeleteOverloads(); }
};

TEST(ClosedLoopSequences, PaperRunsWarmAlongEachRunAgreeWithColdAndKkt) {
  const double scale = env_scale();
  const int stride = static_cast<int>(1.0 / scale + 0.5);
  auto qp = std::make_unique<Qp>();
  auto warm_solver = std::make_unique<Solver>();
  auto cold_solver = std::make_unique<Solver>();
  const auto start = std::chrono::steady_clock::now();
  int qps = 0, referenced = 0, runs = 0;
  for (const char* scenario : {"sine", "random"})
    for (const char* tail : {"hold", "truncated"})
      for (int N : {20, 50, 100, 200}) {
        int warm_max = 0, warm_switch_max = 0, cold_max = 0, fallbacks = 0;
        for (cmpc::sim::ControllerKind c : {cmpc::sim::ControllerKind::Contingency, cmpc::sim::ControllerKind::Regular})
          for (cmpc::Axis axis : {cmpc::Axis::X, cmpc::Axis::Y}) {
            const cmpc::sim::SimConfig cfg = cmpc::sim::load_config(
                std::string(CMPC_SOURCE_DIR) + "/config/paper.toml",
                {"horizon.N=" + std::to_string(N), std::string("horizon.tail=") + tail,
                 std::string("scenario.kind=") + scenario});
            std::vector<cmpc::qpio::CondensedDescription> seq;
            cmpc::sim::AxisRunOptions opt;
            opt.record_ticks = false;
            opt.timing = false;
            opt.qp_sink = [&](const cmpc::sim::QpRecord& r) { seq.push_back(r.qp); };
            (void)cmpc::sim::run_axis(cfg, c, axis, opt);
            CHECK_TRUE(!seq.empty());
            ++runs;
            bool previous_optimal = false, previous_soft = false;
            int index = 0;
            for (const auto& d : seq) {
              std::string err;
              CHECK_TEXT(cmpc::qpio::to_condensed(d, *qp, &err), err.c_str());
              const std::string what = std::string(scenario) + " " + tail + " " + cmpc::sim::to_string(c) + " " +
                                       cmpc::sim::axis_name(axis) + " N=" + std::to_string(N) + " qp " +
                                       std::to_string(index);
              const bool warm = previous_optimal;
              const SolveResult<double> w = warm_solver->solve(*qp, warm ? WarmStart::Shifted : WarmStart::Cold);
              SolveResult<double> cr;
              std::vector<double> cold_z;
              if (N <= 50 && index % stride == 0) {
                const Verified v = verify_solve(*qp, *cold_solver, WarmStart::Cold);
                if (!v.error.empty()) report_instance("solver_closed_loop_failure", *qp, &v.ref);
                CHECK_TEXT(v.error.empty(), (what + " cold: " + v.error).c_str());
                cr = v.result;
                cold_z = v.z;
                ++referenced;
              } else {
                cr = cold_solver->solve(*qp, WarmStart::Cold);
                if (cr.status == SolveStatus::Optimal) {
                  if (index % stride == 0)
                    CHECK_TEXT(kkt_ratio(*cold_solver, *qp) <= 1.0, (what + ": cold KKT").c_str());
                  cold_z = point_of(*cold_solver, *qp).z;
                }
              }
              CHECK_EQUAL_TEXT(static_cast<int>(cr.status), static_cast<int>(w.status), (what + ": warm status").c_str());
              if (w.status == SolveStatus::Optimal) {
                if (index % stride == 0)
                  CHECK_TEXT(kkt_ratio(*warm_solver, *qp) <= 1.0, (what + ": warm KKT").c_str());
                // The solver's own report (its acceptance test), on every QP.
                CHECK_TEXT(w.kkt.max() <= 1e-9 * std::fmax(1.0, std::fabs(w.objective)) + 1e-9,
                           (what + ": warm solver's own KKT report").c_str());
                const double tol = qp->soft ? 1e-9 * std::fmax(1.0, qp->rho / 4e6) : 1e-9;
                CHECK_TEXT(inf_dist(point_of(*warm_solver, *qp).z, cold_z) <= tol,
                           (what + ": warm and cold points differ").c_str());
              }
              if (warm && !previous_soft && !qp->soft) {  // hard after hard: the nominal regime
                warm_max = std::max(warm_max, w.iterations);
              } else if (warm) {
                warm_switch_max = std::max(warm_switch_max, w.iterations);
              }
              cold_max = std::max(cold_max, cr.iterations);
              CHECK_TEXT(w.iterations <= iteration_bound(N) && cr.iterations <= iteration_bound(N),
                         (what + ": a solve beyond the stated iteration bound").c_str());
              const int cap = Solver::default_iteration_cap(qp->kind, qp->horizon, qp->coupled);
              CHECK_TEXT(cr.iterations < cap && w.iterations < cap, (what + ": reached the default cap").c_str());
              fallbacks += qp->soft ? 1 : 0;
              previous_optimal = w.status == SolveStatus::Optimal;
              previous_soft = qp->soft;
              ++index;
              ++qps;
            }
          }
        std::printf("\nclosed loop %s %s N=%d: warm hard-after-hard iterations max %d, warm others max %d, "
                    "cold max %d (bound %d), fallback QPs %d",
                    scenario, tail, N, warm_max, warm_switch_max, cold_max, iteration_bound(N), fallbacks);
      }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("\nclosed loop: %d runs, %d QPs, %d against the dense reference (N <= 50), dense KKT on 1 in %d, "
              "%.1f s\n", runs, qps, referenced, stride, secs);
}
