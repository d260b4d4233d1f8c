// Warm starts change the path, never the answer: along the paper's sine runs (both axes, C1,
// N = 100) and along random sequences of one shape, the Shifted chain, an Unshifted re-solve and a
// cold solve give the same point (1e-10 m); the cold one is checked against the dense reference,
// and every one has its KKT residuals computed independently on the expanded problem (tolerances
// of verify_solve).
#include <memory>

#include "cmpc_qp/qp_family.hpp"
#include "cmpc_qp/sine_run.hpp"
#include "solver_test_support.hpp"

// Last: CppUTest redefines `new` for its leak detector.
#include <CppUTest/TestHarness.h>

using namespace solver_test;

namespace {

constexpr int kN = 100;
using Solver = cmpc::DualActiveSetSolver<double, kN>;
using Qp = CondensedQp<double, kN>;

struct Counters {
  int solves = 0, warm_iterations = 0, cold_iterations = 0;
};

// Solves `qp` three ways: cold against the dense reference (verify_solve), then the Shifted chain
// and an Unshifted re-solve, each with its own KKT check and compared with the cold point.
void solve_three_ways(const Qp& qp, Solver& chain, bool chain_warm, Solver& scratch, Counters& c,
                      const std::string& what) {
  const Verified cold = verify_solve(qp, scratch, WarmStart::Cold);
  if (!cold.error.empty()) report_instance("solver_warm_start_failure", qp, &cold.ref);
  CHECK_TEXT(cold.error.empty(), (what + " cold: " + cold.error).c_str());
  const SolveResult<double> warm = chain.solve(qp, chain_warm ? WarmStart::Shifted : WarmStart::Cold);
  const SolveResult<double> again = scratch.solve(qp, WarmStart::Unshifted);
  c.solves += 3;
  c.warm_iterations += warm.iterations;
  c.cold_iterations += cold.result.iterations;
  STRCMP_EQUAL_TEXT(to_string(cold.result.status), to_string(warm.status), (what + ": warm status").c_str());
  STRCMP_EQUAL_TEXT(to_string(cold.result.status), to_string(again.status), (what + ": unshifted status").c_str());
  if (cold.result.status != SolveStatus::Optimal) return;
  CHECK_TEXT(kkt_ratio(chain, qp) <= 1.0, (what + ": warm KKT").c_str());
  CHECK_TEXT(kkt_ratio(scratch, qp) <= 1.0, (what + ": unshifted KKT").c_str());
  CHECK_TEXT(inf_dist(point_of(chain, qp).z, cold.z) <= 1e-10, (what + ": warm and cold points differ").c_str());
  CHECK_TEXT(inf_dist(point_of(scratch, qp).z, cold.z) <= 1e-10, (what + ": unshifted and cold points differ").c_str());
  // A re-solve from the optimal active set has nothing left to change.
  CHECK_TEXT(again.iterations <= 1, (what + ": an Unshifted re-solve of the same QP iterated").c_str());
}

}  // namespace

TEST_GROUP(WarmStart){};

TEST(WarmStart, SineRunsBothAxesShiftedUnshiftedAndColdAgree) {
  for (cmpc::Axis axis : {cmpc::Axis::X, cmpc::Axis::Y}) {
    auto ctrl = std::make_unique<cmpc::ContingencyAxisController<double, kN>>();
    auto chain = std::make_unique<Solver>();
    auto scratch = std::make_unique<Solver>();
    auto qp = std::make_unique<Qp>();
    Counters c;
    bool chain_warm = false;
    int ticks = 0;
    const bool ran = cmpc::qpio::run_sine<kN>(
        cmpc::qpio::paper_sine(axis), *ctrl,
        [&](const cmpc::qpio::SineTick& t, const Qp& solved, const cmpc::AxisTickOutput<double>& out) {
          *qp = solved;  // copy: the controller overwrites its QP next tick
          solve_three_ways(*qp, *chain, chain_warm, *scratch, c, "tick " + std::to_string(t.k));
          // The controller's own solve (its warm chain) agrees with ours.
          if (out.solve.status == SolveStatus::Optimal)
            DOUBLES_EQUAL(chain->zmp_command(), out.zmp, 1e-10);
          chain_warm = !solved.soft;
          ++ticks;
        });
    CHECK_TRUE(ran);
    CHECK_EQUAL(130, ticks);  // T_init + 7 steps = 1.3 s at dt = 0.01 s
    std::printf("\nsine %s: %d solves, iterations warm %d cold %d\n", axis == cmpc::Axis::X ? "x" : "y",
                c.solves, c.warm_iterations, c.cold_iterations);
    // The point of warm starting: the Shifted chain needs fewer iterations than cold starts.
    CHECK_TRUE(c.warm_iterations < c.cold_iterations);
  }
}

TEST(WarmStart, RandomSequencesOfOneShapeAgree) {
  // A sequence: one random instance, then its boxes and right-hand sides drifting tick by tick
  // (what consecutive ticks look like), so the Shifted start sees a related problem.
  Counters c;
  auto chain = std::make_unique<Solver>();
  auto scratch = std::make_unique<Solver>();
  auto qp = std::make_unique<Qp>();
  for (std::uint64_t seq = 0; seq < 30; ++seq) {
    cmpc::qpio::FamilyOptions opt;
    opt.horizon_min = 5;
    opt.horizon_max = kN;
    opt.p_infeasible = 0.1;
    cmpc::qpio::FamilyInstance inst = cmpc::qpio::generate_instance(cmpc::qpio::instance_seed(77, seq), opt);
    cmpc::qpio::SplitMix r(seq);
    bool warm = false;
    for (int step = 0; step < 12; ++step) {
      std::string err;
      CHECK_TRUE(cmpc::qpio::to_condensed(inst.qp, *qp, &err));
      solve_three_ways(*qp, *chain, warm, *scratch, c, inst.label + " step " + std::to_string(step));
      warm = true;
      // Next tick: boxes move one slice earlier, the last repeats; rhs drifts a little.
      auto& d = inst.qp;
      for (int i = 0; i + 1 < d.horizon; ++i) {
        d.lb[sz(i)] = d.lb[sz(i + 1)];
        d.ub[sz(i)] = d.ub[sz(i + 1)];
      }
      const double w = d.ub[0] - d.lb[0] + 1e-4;
      d.rhs[0] += r.uniform(-0.05, 0.05) * w;
      d.rhs[1] += r.uniform(-0.05, 0.05) * w;
    }
  }
  std::printf("\nrandom sequences: %d solves, iterations warm %d cold %d\n", c.solves, c.warm_iterations,
              c.cold_iterations);
  CHECK_TRUE(c.solves >= 1080);
}

TEST(WarmStart, WarmStartFromAnUnrelatedProblemStillSolves) {
  // The previous active set is a guess, not a promise: after a problem with every bound active on
  // one side, a problem whose optimum sits on the other side must still come out right.
  auto solver = std::make_unique<Solver>();
  auto qp = std::make_unique<Qp>();
  for (ControllerKind kind : {ControllerKind::Contingency, ControllerKind::Regular}) {
    simple_qp(*qp, kind, 60, 2);
    double lo = 0.0;
    for (int i = 0; i < 60; ++i) lo += qp->A(i) * qp->lb(i);
    qp->rhs[0] = qp->rhs[1] = lo;  // only U = lb is feasible
    const Verified a = verify_solve(*qp, *solver, WarmStart::Cold);
    STRCMP_EQUAL(to_string(SolveStatus::Optimal), to_string(a.result.status));
    CHECK_TEXT(a.error.empty(), a.error.c_str());
    double hi = 0.0;
    for (int i = 0; i < 60; ++i) hi += qp->A(i) * qp->ub(i);
    qp->rhs[0] = qp->rhs[1] = 0.999 * hi;  // now (almost) everything at the upper bound
    for (WarmStart w : {WarmStart::Shifted, WarmStart::Unshifted}) {
      const Verified b = verify_solve(*qp, *solver, w);
      CHECK_TEXT(b.error.empty(), b.error.c_str());
      qp->rhs[0] = qp->rhs[1] = lo;
      const Verified back = verify_solve(*qp, *solver, WarmStart::Cold);
      CHECK_TEXT(back.error.empty(), back.error.c_str());
      qp->rhs[0] = qp->rhs[1] = 0.999 * hi;
    }
  }
}
