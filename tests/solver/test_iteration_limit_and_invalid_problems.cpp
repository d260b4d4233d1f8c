// The solver's other outcomes: the iteration cap gives IterationLimit with a finite point, and any
// description that breaks CondensedQp's invariants is InvalidProblem (never a solve, never a crash).
#include <cmath>
#include <limits>
#include <memory>

#include "solver_test_support.hpp"

// Last: CppUTest redefines `new` for its leak detector.
#include <CppUTest/TestHarness.h>

using namespace solver_test;

namespace {
constexpr int kN = 50;
using Qp = CondensedQp<double, kN>;
using Solver = cmpc::DualActiveSetSolver<double, kN>;
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// An instance that needs many active-set changes: a ZMP box that steps up and down.
void zigzag(Qp& qp, ControllerKind kind) {
  simple_qp(qp, kind, kN, 1, 0.0, 0.0);
  for (int i = 0; i < kN; ++i) {
    qp.lb(i) = (i / 5) % 2 == 0 ? 0.0 : 0.03;
    qp.ub(i) = qp.lb(i) + 0.01;
  }
  double s = 0.0;
  for (int i = 0; i < kN; ++i) s += qp.A(i) * (qp.lb(i) + 0.004);
  qp.rhs[0] = s;
  qp.rhs[1] = s + 0.002;
}

}  // namespace

TEST_GROUP(IterationLimit){};

TEST(IterationLimit, CapGivesIterationLimitWithAFinitePoint) {
  auto qp = std::make_unique<Qp>();
  auto solver = std::make_unique<Solver>();
  for (ControllerKind kind : {ControllerKind::Contingency, ControllerKind::Regular}) {
    zigzag(*qp, kind);
    const SolveResult<double> full = solver->solve(*qp, WarmStart::Cold);
    STRCMP_EQUAL(to_string(SolveStatus::Optimal), to_string(full.status));
    CHECK_TRUE(full.iterations >= 3);  // the cap below really cuts the solve short
    for (int cap : {1, 2, full.iterations - 1}) {  // (0 selects the default cap)
      solver->settings().max_iterations = cap;
      const SolveResult<double> r = solver->solve(*qp, WarmStart::Cold);
      STRCMP_EQUAL(to_string(SolveStatus::IterationLimit), to_string(r.status));
      CHECK_TRUE(r.iterations <= cap + 1);
      const auto pt = point_of(*solver, *qp);
      for (double z : pt.z) CHECK_TRUE(std::isfinite(z));
      for (double m : pt.mu) CHECK_TRUE(std::isfinite(m));
      CHECK_TRUE(std::isfinite(r.objective));
    }
    solver->settings().max_iterations = full.iterations;  // exactly enough
    STRCMP_EQUAL(to_string(SolveStatus::Optimal), to_string(solver->solve(*qp, WarmStart::Cold).status));
    solver->settings() = cmpc::SolverSettings<double>{};
  }
}

TEST_GROUP(InvalidProblem){};

TEST(InvalidProblem, EveryBrokenInvariantIsRefused) {
  auto base = std::make_unique<Qp>();
  auto qp = std::make_unique<Qp>();
  auto solver = std::make_unique<Solver>();
  zigzag(*base, ControllerKind::Contingency);
  base->coupled = 2;
  STRCMP_EQUAL(to_string(SolveStatus::Optimal), to_string(solver->solve(*base, WarmStart::Cold).status));
  struct Case {
    const char* what;
    void (*breaks)(Qp&);
  };
  const Case cases[] = {
      {"horizon 0", [](Qp& q) { q.horizon = 0; }},
      {"horizon > NMax", [](Qp& q) { q.horizon = kN + 1; }},
      {"coupled 0", [](Qp& q) { q.coupled = 0; }},
      {"coupled > N", [](Qp& q) { q.coupled = q.horizon + 1; }},
      {"A = 0", [](Qp& q) { q.A(7) = 0.0; }},
      {"A < 0", [](Qp& q) { q.A(0) = -1e-3; }},
      {"A NaN", [](Qp& q) { q.A(3) = kNan; }},
      {"lb > ub", [](Qp& q) { q.lb(9) = q.ub(9) + 1e-6; }},
      {"lb -inf", [](Qp& q) { q.lb(2) = -kInf; }},
      {"ub NaN", [](Qp& q) { q.ub(kN - 1) = kNan; }},
      {"rhs NaN", [](Qp& q) { q.rhs[1] = kNan; }},
      {"rhs inf", [](Qp& q) { q.rhs[0] = kInf; }},
      {"diff_weight 0", [](Qp& q) { q.diff_weight = 0.0; }},
      {"diff_weight NaN", [](Qp& q) { q.diff_weight = kNan; }},
      {"h0 < 0", [](Qp& q) { q.h0 = -1.0; }},
      {"q0 NaN", [](Qp& q) { q.q0 = kNan; }},
      {"soft, rho 0", [](Qp& q) { q.soft = true; q.rho = 0.0; }},
      {"soft, rho inf", [](Qp& q) { q.soft = true; q.rho = kInf; }},
  };
  for (const Case& c : cases) {
    *qp = *base;
    c.breaks(*qp);
    const SolveResult<double> r = solver->solve(*qp, WarmStart::Shifted);
    STRCMP_EQUAL_TEXT(to_string(SolveStatus::InvalidProblem), to_string(r.status), c.what);
  }
  // C2 ignores `coupled`, so that field cannot make a C2 description invalid.
  *qp = *base;
  qp->kind = ControllerKind::Regular;
  qp->coupled = 0;
  STRCMP_EQUAL(to_string(SolveStatus::Optimal), to_string(solver->solve(*qp, WarmStart::Cold).status));
  // A negative iteration cap is an invalid request too.
  solver->settings().max_iterations = -1;
  STRCMP_EQUAL(to_string(SolveStatus::InvalidProblem), to_string(solver->solve(*base, WarmStart::Cold).status));
  // And the solver recovers: the next valid solve is optimal (cold, since the last was invalid).
  solver->settings() = cmpc::SolverSettings<double>{};
  STRCMP_EQUAL(to_string(SolveStatus::Optimal), to_string(solver->solve(*base, WarmStart::Shifted).status));
}
