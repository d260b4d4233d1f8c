// The dense reference is itself checked: on small instances of the family it agrees with
// exhaustive enumeration of working sets (verdict exactly, solution 1e-9, objective 1e-10
// relative), and it solves a textbook QP with a known answer.
#include <memory>

#include "cmpc_qp/qp_family.hpp"
#include "solver_test_support.hpp"

// Last: CppUTest redefines `new` for its leak detector.
#include <CppUTest/TestHarness.h>

using namespace solver_test;

TEST_GROUP(DenseReference){};

TEST(DenseReference, AgreesWithEnumerationOfWorkingSets) {
  auto qp = std::make_unique<CondensedQp<double, 8>>();
  int optimal = 0, infeasible = 0;
  for (std::uint64_t i = 0; i < 400; ++i) {
    cmpc::qpio::FamilyOptions o;
    o.horizon_min = 1;
    o.horizon_max = i % 2 == 0 ? 4 : 8;  // C1 at N = 4 has 8 variables (+2 slacks when soft)
    o.p_contingency = i % 2 == 0 ? 1.0 : 0.0;
    o.p_infeasible = 0.3;
    o.p_soft = 0.15;
    const cmpc::qpio::FamilyInstance inst = cmpc::qpio::generate_instance(cmpc::qpio::instance_seed(11, i), o);
    std::string err;
    CHECK_TRUE(cmpc::qpio::to_condensed(inst.qp, *qp, &err));
    const cmpc_ref::DenseQp d = dense_expansion(*qp);
    const cmpc_ref::RefResult a = cmpc_ref::solve_reference(d);
    const cmpc_ref::RefResult b = cmpc_ref::solve_by_enumeration(d);
    CHECK_TEXT(a.status != cmpc_ref::RefStatus::Failed, (inst.label + ": " + a.note).c_str());
    STRCMP_EQUAL_TEXT(ref_status(b.status), ref_status(a.status), inst.label.c_str());
    if (a.status != cmpc_ref::RefStatus::Optimal) {
      ++infeasible;
      continue;
    }
    ++optimal;
    CHECK_TEXT(inf_dist(a.x, b.x) <= 1e-9, inst.label.c_str());
    DOUBLES_EQUAL(b.objective, a.objective, 1e-10 * std::fmax(1e-6, std::fabs(b.objective)) + gradient_l1(d, a.x) * inf_dist(a.x, b.x));
  }
  CHECK_TRUE(optimal > 100 && infeasible > 40);
}

TEST(DenseReference, TextbookQpWithKnownAnswer) {
  // min (x0 - 1)^2 + (x1 - 2.5)^2 = 0.5 x'(2I)x - (2, 5)'x + const, s.t. x0 + x1 = 2,
  // 0 <= x0 <= 10, 0 <= x1 <= 1.5: the unconstrained-on-the-line optimum (0.25, 1.75) violates
  // x1 <= 1.5, so the answer is (0.5, 1.5).
  cmpc_ref::DenseQp d;
  d.n = 2;
  d.m = 1;
  d.P = {2, 0, 0, 2};
  d.q = {-2, -5};
  d.A = {1, 1};
  d.b = {2};
  d.lb = {0, 0};
  d.ub = {10, 1.5};
  const cmpc_ref::RefResult r = cmpc_ref::solve_reference(d);
  STRCMP_EQUAL(ref_status(cmpc_ref::RefStatus::Optimal), ref_status(r.status));
  DOUBLES_EQUAL(0.5, r.x[0], 1e-14);
  DOUBLES_EQUAL(1.5, r.x[1], 1e-14);
  d.b = {20};  // beyond 10 + 1.5: infeasible
  STRCMP_EQUAL(ref_status(cmpc_ref::RefStatus::Infeasible), ref_status(cmpc_ref::solve_reference(d).status));
  STRCMP_EQUAL(ref_status(cmpc_ref::RefStatus::Infeasible), ref_status(cmpc_ref::solve_by_enumeration(d).status));
}
