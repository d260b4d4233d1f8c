// The closed-form feasibility test of contract section 8 against brute force: the tick's QP is
// feasible iff the linear program {boxes, coupling, stability rows} has a feasible basic solution.
// The brute force knows nothing of sums over branches: it eliminates the coupling by sharing the
// first n variables, then enumerates every basis (one free variable per equality row, the others
// at a bound) and solves the small square system. A non-empty bounded polytope has a vertex, and
// every vertex is such a basic solution, so the enumeration decides feasibility exactly.
//
// Instances whose closed-form margin is within 1e-9 (double) or 1e-5 (float) of zero are left to
// the boundary tests below, which hit the boundary exactly in binary arithmetic.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>

#include "cmpc/feasibility.hpp"
#include "cmpc/mpc_formulation.hpp"
#include "cmpc/stability_constraint.hpp"
#include "test_support.hpp"

#include <CppUTest/TestHarness.h>

namespace {

using cmpc::ControllerKind;

constexpr int kMaxHorizon = 8;
constexpr int kMaxVariables = 2 * kMaxHorizon;

// An LP feasibility problem: M x = r (one or two rows), lo <= x <= hi, at most 16 variables.
struct BoxLp {
  int rows = 0;
  int variables = 0;
  double M[2][kMaxVariables]{};
  double r[2]{};
  double lo[kMaxVariables]{};
  double hi[kMaxVariables]{};
};

// True iff some basic solution is feasible (bounds to 1e-12 absolute, far inside the margins kept).
bool has_feasible_vertex(const BoxLp& lp) {
  const double tol = 1e-12;
  int free_var[2] = {0, 0};
  const auto try_basis = [&]() {
    // Bounded variables: every variable outside the basis, at lo (bit 0) or hi (bit 1).
    int fixed[kMaxVariables];
    int fixed_count = 0;
    for (int v = 0; v < lp.variables; ++v)
      if (v != free_var[0] && (lp.rows < 2 || v != free_var[1])) fixed[fixed_count++] = v;
    double residual[2] = {lp.r[0], lp.r[1]};
    for (int f = 0; f < fixed_count; ++f)
      for (int row = 0; row < lp.rows; ++row) residual[row] -= lp.M[row][fixed[f]] * lp.lo[fixed[f]];
    const double det = lp.rows == 1 ? lp.M[0][free_var[0]]
                                    : lp.M[0][free_var[0]] * lp.M[1][free_var[1]] -
                                          lp.M[0][free_var[1]] * lp.M[1][free_var[0]];
    if (std::fabs(det) < 1e-14) return false;  // not a basis
    // Walk all 2^fixed_count bound patterns in Gray-code order: one variable changes per step.
    const std::uint32_t patterns = 1u << fixed_count;
    for (std::uint32_t g = 0;; ++g) {
      double x0, x1 = 0;
      if (lp.rows == 1) {
        x0 = residual[0] / det;
      } else {
        x0 = (residual[0] * lp.M[1][free_var[1]] - lp.M[0][free_var[1]] * residual[1]) / det;
        x1 = (lp.M[0][free_var[0]] * residual[1] - residual[0] * lp.M[1][free_var[0]]) / det;
      }
      const bool inside0 = x0 >= lp.lo[free_var[0]] - tol && x0 <= lp.hi[free_var[0]] + tol;
      const bool inside1 = lp.rows == 1 || (x1 >= lp.lo[free_var[1]] - tol && x1 <= lp.hi[free_var[1]] + tol);
      if (inside0 && inside1) return true;
      if (g + 1 == patterns) break;
      // Gray code g -> g+1 flips the lowest set bit of g+1.
      const int bit = __builtin_ctz(g + 1);
      const std::uint32_t gray_next = (g + 1) ^ ((g + 1) >> 1);
      const bool to_hi = (gray_next >> bit) & 1u;
      const int v = fixed[bit];
      const double delta = (lp.hi[v] - lp.lo[v]) * (to_hi ? 1.0 : -1.0);
      for (int row = 0; row < lp.rows; ++row) residual[row] -= lp.M[row][v] * delta;
    }
    return false;
  };
  if (lp.rows == 1) {
    for (free_var[0] = 0; free_var[0] < lp.variables; ++free_var[0])
      if (try_basis()) return true;
    return false;
  }
  for (free_var[0] = 0; free_var[0] < lp.variables; ++free_var[0])
    for (free_var[1] = free_var[0] + 1; free_var[1] < lp.variables; ++free_var[1])
      if (try_basis()) return true;
  return false;
}

// The tick QP as an LP over independent variables: C1 keeps one copy of the n coupled elements
// (shared), then U_u[n..N-1], then U_l[n..N-1]. only_branch >= 0: that branch's row alone.
template <int NMax>
BoxLp lp_of(const cmpc::CondensedQp<double, NMax>& qp, int only_branch = -1) {
  BoxLp lp;
  const int N = qp.horizon;
  if (qp.kind == ControllerKind::Regular || only_branch >= 0) {
    const int branch = only_branch >= 0 ? only_branch : 0;
    lp.rows = 1;
    lp.variables = N;
    for (int i = 0; i < N; ++i) {
      lp.M[0][i] = qp.A(i);
      lp.lo[i] = qp.lb(i);
      lp.hi[i] = qp.ub(i);
    }
    lp.r[0] = qp.rhs[branch];
    return lp;
  }
  const int n = qp.coupled;
  lp.rows = 2;
  lp.variables = n + 2 * (N - n);
  for (int i = 0; i < N; ++i) {
    lp.M[0][i] = qp.A(i);  // U_u[i], or the shared copy for i < n
    lp.lo[i] = qp.lb(i);
    lp.hi[i] = qp.ub(i);
    const int l_index = i < n ? i : N + (i - n);  // U_l[i] is the shared copy for i < n
    lp.M[1][l_index] = qp.A(i);
    lp.lo[l_index] = qp.lb(i);
    lp.hi[l_index] = qp.ub(i);
  }
  lp.r[0] = qp.rhs[0];
  lp.r[1] = qp.rhs[1];
  return lp;
}

// Random tick QPs: stability weights of a random LIP or arbitrary positive weights; boxes that are
// sometimes a single point; rhs spread a little beyond each branch's reachable range.
cmpc::CondensedQp<double, kMaxHorizon> random_qp(cmpc_test::Random& rng, ControllerKind kind) {
  cmpc::CondensedQp<double, kMaxHorizon> qp;
  qp.kind = kind;
  qp.horizon = rng.integer(2, kMaxHorizon);
  qp.coupled = kind == ControllerKind::Contingency ? rng.integer(1, std::min(3, qp.horizon)) : 0;
  if (rng.chance(0.5)) {
    const double omega = rng.uniform(2.0, 12.0), horizon_time = rng.uniform(0.05, 1.5);
    cmpc::stability_weights<double, kMaxHorizon>(omega, horizon_time / qp.horizon, qp.horizon,
                                                 rng.chance(0.5) ? cmpc::TailMode::Hold : cmpc::TailMode::Truncated,
                                                 qp.A);
  } else {
    for (int i = 0; i < qp.horizon; ++i) qp.A(i) = rng.log_uniform(1e-3, 1.0);
  }
  for (int i = 0; i < qp.horizon; ++i) {
    qp.lb(i) = rng.uniform(-1.0, 1.0);
    // A point box on a coupled element would pin the shared sum and make every feasible C1
    // instance's margin exactly 0 (see CoupledPointBoxesGiveZeroMargin).
    const bool point_allowed = kind == ControllerKind::Regular || i >= qp.coupled;
    qp.ub(i) = point_allowed && rng.chance(0.1) ? qp.lb(i) : qp.lb(i) + rng.uniform(0.0, 0.6);
  }
  double lo = 0, hi = 0;
  for (int i = 0; i < qp.horizon; ++i) {
    lo += qp.A(i) * qp.lb(i);
    hi += qp.A(i) * qp.ub(i);
  }
  for (int j = 0; j < 2; ++j) qp.rhs[j] = lo + (hi - lo) * rng.uniform(-0.2, 1.2) + rng.uniform(-0.01, 0.01);
  return qp;
}

template <typename T, typename From>
cmpc::CondensedQp<T, kMaxHorizon> cast_qp(const cmpc::CondensedQp<From, kMaxHorizon>& qp) {
  cmpc::CondensedQp<T, kMaxHorizon> out;
  out.kind = qp.kind;
  out.horizon = qp.horizon;
  out.coupled = qp.coupled;
  out.A = qp.A.template cast<T>();
  out.lb = qp.lb.template cast<T>();
  out.ub = qp.ub.template cast<T>();
  out.rhs[0] = T(qp.rhs[0]);
  out.rhs[1] = T(qp.rhs[1]);
  return out;
}

struct Tally {
  int feasible = 0, infeasible = 0, coupling_only = 0, near_boundary = 0;
};

// Compares check_feasibility<T> with brute force on `count` random instances. For float the
// instance is first rounded to float and the brute force runs on exactly those values.
template <typename T>
Tally compare_random(ControllerKind kind, std::uint64_t seed, int count, double boundary_guard) {
  cmpc_test::Random rng(seed);
  Tally tally;
  for (int n = 0; n < count; ++n) {
    const cmpc::CondensedQp<T, kMaxHorizon> qp = cast_qp<T>(random_qp(rng, kind));
    CHECK(qp.validate() == cmpc::Status::Ok);
    const cmpc::FeasibilityReport<T> report = cmpc::check_feasibility(qp);
    CHECK_EQUAL(report.margin >= T(0), report.feasible);
    if (std::fabs(double(report.margin)) <= boundary_guard) {
      ++tally.near_boundary;
      continue;
    }
    const cmpc::CondensedQp<double, kMaxHorizon> exact = cast_qp<double>(qp);
    const bool brute = has_feasible_vertex(lp_of(exact));
    if (brute != report.feasible) {
      FAIL(("closed form says " + std::string(report.feasible ? "feasible" : "infeasible") +
            " at instance " + std::to_string(n) + " (N = " + std::to_string(qp.horizon) +
            ", n = " + std::to_string(qp.coupled) + ", margin " + std::to_string(double(report.margin)) + ")")
               .c_str());
    }
    (brute ? tally.feasible : tally.infeasible)++;
    if (!brute && kind == ControllerKind::Contingency && has_feasible_vertex(lp_of(exact, 0)) &&
        has_feasible_vertex(lp_of(exact, 1)))
      ++tally.coupling_only;  // each branch alone is feasible; only the shared elements are not
  }
  return tally;
}

}  // namespace

TEST_GROUP(FeasibilityMatchesVertexLp){};

TEST(FeasibilityMatchesVertexLp, BruteForceSeesCouplingAndBoxes) {
  // N = 2, n = 1, A = (0.5, 0.5), boxes [0, 1]: feasible iff |rhs_u - rhs_l| <= 0.5, and each
  // rhs in [0, 1].
  cmpc::CondensedQp<double, kMaxHorizon> qp;
  qp.horizon = 2;
  qp.coupled = 1;
  qp.A(0) = qp.A(1) = 0.5;
  qp.lb(0) = qp.lb(1) = 0.0;
  qp.ub(0) = qp.ub(1) = 1.0;
  qp.rhs[0] = 0.7;
  qp.rhs[1] = 0.3;
  CHECK(has_feasible_vertex(lp_of(qp)));
  qp.rhs[1] = 0.1;
  CHECK_FALSE(has_feasible_vertex(lp_of(qp)));
  CHECK(has_feasible_vertex(lp_of(qp, 0)));
  CHECK(has_feasible_vertex(lp_of(qp, 1)));
  qp.rhs[0] = qp.rhs[1] = 1.1;
  CHECK_FALSE(has_feasible_vertex(lp_of(qp)));
}

TEST(FeasibilityMatchesVertexLp, ContingencyRandomInstancesDouble) {
  const Tally t = compare_random<double>(ControllerKind::Contingency, 11, 2000, 1e-9);
  CHECK(t.feasible > 400);
  CHECK(t.infeasible > 400);
  CHECK(t.coupling_only > 20);
  CHECK(t.near_boundary < 10);
}

TEST(FeasibilityMatchesVertexLp, RegularRandomInstancesDouble) {
  const Tally t = compare_random<double>(ControllerKind::Regular, 12, 3000, 1e-9);
  CHECK(t.feasible > 600);
  CHECK(t.infeasible > 600);
  CHECK(t.near_boundary < 10);
}

TEST(FeasibilityMatchesVertexLp, ContingencyRandomInstancesFloat) {
  const Tally t = compare_random<float>(ControllerKind::Contingency, 13, 1000, 1e-5);
  CHECK(t.feasible > 200);
  CHECK(t.infeasible > 200);
  CHECK(t.near_boundary < 10);
}

TEST(FeasibilityMatchesVertexLp, RegularRandomInstancesFloat) {
  const Tally t = compare_random<float>(ControllerKind::Regular, 14, 1500, 1e-5);
  CHECK(t.feasible > 300);
  CHECK(t.infeasible > 300);
  CHECK(t.near_boundary < 10);
}

// Exactly on the boundary (all numbers binary-exact): margin 0 counts as feasible, one ulp beyond
// does not.
TEST(FeasibilityMatchesVertexLp, ExactBoundaryIsFeasibleAndOneUlpBeyondIsNot) {
  cmpc::CondensedQp<double, kMaxHorizon> c2;
  c2.kind = ControllerKind::Regular;
  c2.horizon = 3;
  c2.A(0) = 0.5;
  c2.A(1) = 0.25;
  c2.A(2) = 0.25;
  c2.lb << -1.0, -0.5, 0.25, 0, 0, 0, 0, 0;
  c2.ub << 1.0, 0.5, 0.75, 0, 0, 0, 0, 0;
  c2.rhs[0] = 0.5 * -1.0 + 0.25 * -0.5 + 0.25 * 0.25;  // everything at its lower bound
  auto r = cmpc::check_feasibility(c2);
  CHECK(r.feasible);
  DOUBLES_EQUAL(0.0, r.margin, 0.0);
  c2.rhs[0] = std::nextafter(c2.rhs[0], -1.0);
  CHECK_FALSE(cmpc::check_feasibility(c2).feasible);
  c2.rhs[0] = 0.5 + 0.125 + 0.1875;  // everything at its upper bound
  CHECK(cmpc::check_feasibility(c2).feasible);
  c2.rhs[0] = std::nextafter(c2.rhs[0], 2.0);
  CHECK_FALSE(cmpc::check_feasibility(c2).feasible);

  // C1, N = 2, n = 1, A = (0.5, 0.5), boxes [0, 1]: the shared element must be 0.25 exactly.
  cmpc::CondensedQp<double, kMaxHorizon> c1;
  c1.horizon = 2;
  c1.coupled = 1;
  c1.A(0) = c1.A(1) = 0.5;
  c1.lb(0) = c1.lb(1) = 0.0;
  c1.ub(0) = c1.ub(1) = 1.0;
  c1.rhs[0] = 0.75;
  c1.rhs[1] = 0.25;
  r = cmpc::check_feasibility(c1);
  CHECK(r.feasible);
  DOUBLES_EQUAL(0.0, r.margin, 0.0);
  c1.rhs[1] = std::nextafter(0.25, 0.0);
  CHECK_FALSE(cmpc::check_feasibility(c1).feasible);
}

// The margin is the width of the shared sum's interval, so a point box on the coupled elements
// gives margin 0 for every feasible rhs, however far from infeasible: a property of the telemetry
// worth knowing (the gait never produces point boxes: validate() demands d > 0).
TEST(FeasibilityMatchesVertexLp, CoupledPointBoxesGiveZeroMargin) {
  cmpc::CondensedQp<double, kMaxHorizon> c1;
  c1.horizon = 3;
  c1.coupled = 1;
  c1.A(0) = 0.5;
  c1.A(1) = c1.A(2) = 0.25;
  c1.lb << 0.25, -1.0, -1.0, 0, 0, 0, 0, 0;
  c1.ub << 0.25, 1.0, 1.0, 0, 0, 0, 0, 0;
  c1.rhs[0] = c1.rhs[1] = 0.125;  // the middle of what the free elements can reach
  const auto r = cmpc::check_feasibility(c1);
  CHECK(r.feasible);
  DOUBLES_EQUAL(0.0, r.margin, 0.0);
  CHECK(has_feasible_vertex(lp_of(c1)));
}

TEST(FeasibilityMatchesVertexLp, SoftFallbackIsAlwaysFeasible) {
  cmpc_test::Random rng(15);
  for (int n = 0; n < 200; ++n) {
    auto qp = random_qp(rng, n % 2 ? ControllerKind::Regular : ControllerKind::Contingency);
    qp.rhs[0] += 100.0;  // far out of reach of any box
    CHECK_FALSE(cmpc::check_feasibility(qp).feasible);
    qp.soft = true;
    qp.rho = 1e6;
    CHECK(cmpc::check_feasibility(qp).feasible);
  }
}

// Contract section 5: with the paper's gait the hull keeps tick 0 feasible, while a foot-sized box
// moving from the midpoint makes it infeasible (the ZMP must first move towards the swing foot).
TEST(FeasibilityMatchesVertexLp, InitialRegionDecidesTickZeroAsTheContractSays) {
  for (cmpc::InitRegion init : {cmpc::InitRegion::Hull, cmpc::InitRegion::Moving}) {
    cmpc::GaitParams<double> gait;
    gait.init_region = init;
    cmpc::ContingencyMpc<double, 100, 1> c1;
    auto params = cmpc_test::paper_params_x<double>();
    params.bounds.a_min = -0.22;  // the sine scenario's y axis
    params.bounds.a_max = 0.22;
    params.bounds.j_min = -2;
    params.bounds.j_max = 2;
    CHECK(c1.configure(params, gait, cmpc::Axis::Y) == cmpc::Status::Ok);
    cmpc::CondensedQp<double, 100> qp;
    cmpc::TickTerms<double> terms;
    CHECK(c1.assemble(0, cmpc::AxisMeasurement<double>{}, c1.initial_zmp(), qp, terms) == cmpc::Status::Ok);
    CHECK_EQUAL(init == cmpc::InitRegion::Hull, terms.feasibility.feasible);
    CHECK(terms.feasibility.feasible == cmpc::check_feasibility(qp).feasible);
  }
}
