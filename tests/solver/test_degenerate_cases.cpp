// Degenerate and edge instances, each checked against the dense reference, the closed form and
// independent KKT residuals (verify_solve's tolerances), plus the property that names the case.
#include <memory>

#include "solver_test_support.hpp"

// Last: CppUTest redefines `new` for its leak detector.
#include <CppUTest/TestHarness.h>

using namespace solver_test;

namespace {

constexpr int kN = 40;
using Qp = CondensedQp<double, kN>;
using Solver = cmpc::DualActiveSetSolver<double, kN>;

const ControllerKind kKinds[] = {ControllerKind::Contingency, ControllerKind::Regular};

// sum_i A_i v_i in slice order: the closed form's own summation, so an rhs built with it sits
// exactly on the reachable interval's end.
double weighted(const Qp& qp, bool upper) {
  double s = 0.0;
  for (int i = 0; i < qp.horizon; ++i) s += qp.A(i) * (upper ? qp.ub(i) : qp.lb(i));
  return s;
}

Verified solve_checked(const Qp& qp, const char* what) {
  auto solver = std::make_unique<Solver>();
  const Verified v = verify_solve(qp, *solver);
  if (!v.error.empty()) report_instance(std::string("solver_degenerate_") + what, qp, &v.ref);
  CHECK_TEXT(v.error.empty(), (std::string(what) + ": " + v.error).c_str());
  return v;
}

}  // namespace

TEST_GROUP(Degenerate){};

TEST(Degenerate, PointBoxesOnSomeSlices) {
  auto qp = std::make_unique<Qp>();
  for (ControllerKind kind : kKinds) {
    simple_qp(*qp, kind, 30, 2, -0.02, 0.03);
    for (int i = 0; i < 30; i += 3) qp->lb(i) = qp->ub(i) = 0.001 * i - 0.01;
    qp->rhs[0] = 0.004;
    qp->rhs[1] = -0.006;
    const Verified v = solve_checked(*qp, "point_boxes_some");
    STRCMP_EQUAL(to_string(SolveStatus::Optimal), to_string(v.result.status));
    for (int i = 0; i < 30; i += 3) DOUBLES_EQUAL(qp->lb(i), v.z[sz(i)], 0.0);  // exactly on the point
  }
}

TEST(Degenerate, PointBoxesOnEverySliceAndExactRhs) {
  auto qp = std::make_unique<Qp>();
  for (ControllerKind kind : kKinds) {
    simple_qp(*qp, kind, 25, 1);
    for (int i = 0; i < 25; ++i) qp->lb(i) = qp->ub(i) = 0.25 - 0.01 * i;
    qp->rhs[0] = qp->rhs[1] = weighted(*qp, false);  // the one feasible point
    const Verified v = solve_checked(*qp, "point_boxes_all");
    STRCMP_EQUAL(to_string(SolveStatus::Optimal), to_string(v.result.status));
    // Within rounding: a point-box slice may stay free in the working set and be computed, not set.
    double off = 0.0;
    for (int i = 0; i < qp->num_variables(); ++i) off = std::fmax(off, std::fabs(qp->lb(i % 25) - v.z[sz(i)]));
    std::printf("\npoint boxes everywhere (%s): max |z - lb| = %.3g\n", kind == ControllerKind::Contingency ? "C1" : "C2", off);
    CHECK(off <= 1e-13);  // C2 measured 3e-14: the row keeps one slice free and solves for it
    // Any other rhs (well away from rounding) has no solution.
    qp->rhs[0] += 1e-6;
    const Verified w = solve_checked(*qp, "point_boxes_all_infeasible");
    STRCMP_EQUAL(to_string(SolveStatus::Infeasible), to_string(w.result.status));
  }
}

TEST(Degenerate, EveryVariableAtItsBound) {
  auto qp = std::make_unique<Qp>();
  for (ControllerKind kind : kKinds)
    for (bool upper : {false, true}) {
      simple_qp(*qp, kind, 35, 3, -0.01, 0.02);
      qp->rhs[0] = qp->rhs[1] = weighted(*qp, upper);  // reachable only with every slice at the bound
      const Verified v = solve_checked(*qp, upper ? "all_at_upper" : "all_at_lower");
      STRCMP_EQUAL(to_string(SolveStatus::Optimal), to_string(v.result.status));
      for (int i = 0; i < qp->num_variables(); ++i) DOUBLES_EQUAL(upper ? 0.02 : -0.01, v.z[sz(i)], 1e-12);
    }
}

TEST(Degenerate, FreeSegmentWithNoBoundActiveIsConstant) {
  // Wide boxes, w_prev = 0: the cheapest plan meeting A'U = rhs is constant, U = rhs / sum A.
  auto qp = std::make_unique<Qp>();
  for (ControllerKind kind : kKinds) {
    simple_qp(*qp, kind, 40, 1, -1.0, 1.0);
    qp->rhs[0] = qp->rhs[1] = 0.123;
    const Verified v = solve_checked(*qp, "free_segment");
    STRCMP_EQUAL(to_string(SolveStatus::Optimal), to_string(v.result.status));
    double sum_a = 0.0;
    for (int i = 0; i < 40; ++i) sum_a += qp->A(i);
    for (double z : v.z) DOUBLES_EQUAL(0.123 / sum_a, z, 1e-12);
    DOUBLES_EQUAL(0.0, v.result.objective, 1e-20);
  }
}

TEST(Degenerate, TinyBoxesNanometreWide) {
  auto qp = std::make_unique<Qp>();
  for (ControllerKind kind : kKinds) {
    simple_qp(*qp, kind, 30, 2, 0.0, 0.0);
    for (int i = 0; i < 30; ++i) {
      qp->lb(i) = 0.05 + 0.002 * std::sin(0.3 * i);
      qp->ub(i) = qp->lb(i) + 1e-9;
    }
    const double lo = weighted(*qp, false), hi = weighted(*qp, true);
    qp->rhs[0] = lo + 0.3 * (hi - lo);
    qp->rhs[1] = lo + 0.7 * (hi - lo);
    const Verified v = solve_checked(*qp, "tiny_boxes");
    STRCMP_EQUAL(to_string(SolveStatus::Optimal), to_string(v.result.status));
    for (int i = 0; i < qp->num_variables(); ++i) {
      CHECK(v.z[sz(i)] >= qp->lb(i % 30) - 1e-15);
      CHECK(v.z[sz(i)] <= qp->ub(i % 30) + 1e-15);
    }
  }
}

TEST(Degenerate, EqualEnvelopesGiveIdenticalBranches) {
  // rhs[0] == rhs[1]: both branches face the same problem, so U_u == U_l, for n < N and n = N.
  auto qp = std::make_unique<Qp>();
  for (int n : {1, 3, 20}) {
    simple_qp(*qp, ControllerKind::Contingency, 20, n, -0.01, 0.015);
    for (int i = 0; i < 20; ++i) qp->ub(i) = 0.015 - 0.001 * i;
    qp->rhs[0] = qp->rhs[1] = 0.002;
    const Verified v = solve_checked(*qp, "equal_envelopes");
    STRCMP_EQUAL(to_string(SolveStatus::Optimal), to_string(v.result.status));
    for (int i = 0; i < 20; ++i) DOUBLES_EQUAL(v.z[sz(i)], v.z[sz(20 + i)], 1e-12);
  }
}

TEST(Degenerate, FullyCoupledWithDifferentEnvelopesIsInfeasibleUnlessSoft) {
  auto qp = std::make_unique<Qp>();
  simple_qp(*qp, ControllerKind::Contingency, 10, 10, -0.01, 0.01);
  qp->rhs[0] = 0.001;
  qp->rhs[1] = -0.001;
  const Verified hard = solve_checked(*qp, "fully_coupled_hard");
  STRCMP_EQUAL(to_string(SolveStatus::Infeasible), to_string(hard.result.status));
  qp->soft = true;
  qp->rho = 4e6;
  const Verified soft = solve_checked(*qp, "fully_coupled_soft");
  STRCMP_EQUAL(to_string(SolveStatus::Optimal), to_string(soft.result.status));
}

TEST(Degenerate, ShortestHorizons) {
  auto qp = std::make_unique<Qp>();
  for (ControllerKind kind : kKinds)
    for (int N : {1, 2, 3})
      for (double w_prev : {0.0, 5.0}) {
        simple_qp(*qp, kind, N, 1, -0.01, 0.01);
        qp->h0 = 2.0 * w_prev;
        qp->q0 = -2.0 * w_prev * 0.004;
        qp->rhs[0] = 0.003;
        qp->rhs[1] = 0.0028;  // close envelopes: the short tails can absorb the difference
        const Verified v = solve_checked(*qp, "short_horizon");
        // C1 with N = n = 1 and different envelopes is infeasible; everything else is feasible.
        const bool expect_feasible = !(kind == ControllerKind::Contingency && N == 1);
        STRCMP_EQUAL(to_string(expect_feasible ? SolveStatus::Optimal : SolveStatus::Infeasible), to_string(v.result.status));
      }
}

TEST(Degenerate, SoftQpOfAFeasibleProblemKeepsTheSlackTiny) {
  // rho = 1e6 * max diag: the fallback of a feasible QP is within rounding of the hard optimum.
  auto qp = std::make_unique<Qp>();
  simple_qp(*qp, ControllerKind::Contingency, 30, 1, -0.01, 0.01);
  qp->rhs[0] = 0.004;
  qp->rhs[1] = -0.003;
  const Verified hard = solve_checked(*qp, "soft_vs_hard_hard");
  qp->soft = true;
  qp->rho = 4e6;
  const Verified soft = solve_checked(*qp, "soft_vs_hard_soft");
  for (int i = 0; i < 60; ++i) DOUBLES_EQUAL(hard.z[sz(i)], soft.z[sz(i)], 1e-8);
  CHECK(std::fabs(soft.z[60]) < 1e-8 && std::fabs(soft.z[61]) < 1e-8);
}
