// Translation invariance of the hold-tail problem (contract section 4): moving the whole problem
// by c (state, z_prev and every box) moves the stability rows' right-hand sides by c, and maps
// every feasible plan U to the feasible plan U + c of the same cost. With the truncated tail the
// shifted plan misses the stability rows by c e^{-omega T_c}, which is what this test would see
// if sum A_i != 1.
//
// Tolerances, relative to s = 1 + |c| + |rhs| (m): double 1e-14 s on rhs and row residuals,
// 1e-14 (1 + c^2) on costs; float 2e-6 s and 1e-6 (1 + c^2). Shifts c go up to 3 m. The largest
// errors seen: double 3e-16 and 2e-16, float 2.4e-7 and 8e-8.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>

#include "cmpc/mpc_formulation.hpp"
#include "test_support.hpp"
#include "translation_cases.hpp"

#include <CppUTest/TestHarness.h>

namespace {

using cmpc::ControllerKind;
using cmpc::TailMode;

constexpr int kN = 100;

template <typename T>
using Qp = cmpc::CondensedQp<T, kN>;
template <typename T>
using Plan = Eigen::Matrix<T, kN, 1>;

// A point of the QP: U[0] (C2) or U[0], U[1] (C1: u, l).
template <typename T>
struct PlanPair {
  Plan<T> U[2];
};

// Spreads a wanted sum over a stretch of boxes: U_i = lb_i + tau (ub_i - lb_i) with one tau.
template <typename T>
void fill_with_sum(const Qp<T>& qp, int begin, int end, T sum, Plan<T>& U) {
  T lo = T(0), width = T(0);
  for (int i = begin; i < end; ++i) {
    lo += qp.A(i) * qp.lb(i);
    width += qp.A(i) * (qp.ub(i) - qp.lb(i));
  }
  const T tau = (sum - lo) / width;
  for (int i = begin; i < end; ++i) U(i) = qp.lb(i) + tau * (qp.ub(i) - qp.lb(i));
}

// A feasible point of a feasible hard QP, built from the boxes (the test checks it independently).
template <typename T>
PlanPair<T> feasible_point(const Qp<T>& qp) {
  PlanPair<T> p;
  const int N = qp.horizon;
  if (qp.kind == ControllerKind::Regular) {
    fill_with_sum(qp, 0, N, qp.rhs[0], p.U[0]);
    p.U[1] = p.U[0];
    return p;
  }
  const int n = qp.coupled;
  T s_lo = T(0), s_hi = T(0), t_lo = T(0), t_hi = T(0);
  for (int i = 0; i < n; ++i) {
    s_lo += qp.A(i) * qp.lb(i);
    s_hi += qp.A(i) * qp.ub(i);
  }
  for (int i = n; i < N; ++i) {
    t_lo += qp.A(i) * qp.lb(i);
    t_hi += qp.A(i) * qp.ub(i);
  }
  // The shared sum S: inside its own range and leaving each branch's remainder reachable.
  T lo = s_lo, hi = s_hi;
  for (int j = 0; j < 2; ++j) {
    lo = std::max(lo, qp.rhs[j] - t_hi);
    hi = std::min(hi, qp.rhs[j] - t_lo);
  }
  const T S = (lo + hi) / T(2);
  fill_with_sum(qp, 0, n, S, p.U[0]);
  p.U[1] = p.U[0];
  for (int j = 0; j < 2; ++j) fill_with_sum(qp, n, N, qp.rhs[j] - S, p.U[j]);
  return p;
}

// Largest violation of boxes, coupling and stability rows (m).
template <typename T>
double violation(const Qp<T>& qp, const PlanPair<T>& p) {
  double worst = 0;
  for (int j = 0; j < qp.branches(); ++j) {
    long double row = 0;
    for (int i = 0; i < qp.horizon; ++i) {
      worst = std::max(worst, double(qp.lb(i) - p.U[j](i)));
      worst = std::max(worst, double(p.U[j](i) - qp.ub(i)));
      row += static_cast<long double>(qp.A(i)) * p.U[j](i);
    }
    worst = std::max(worst, double(std::fabs(row - static_cast<long double>(qp.rhs[j]))));
  }
  if (qp.kind == ControllerKind::Contingency)
    for (int i = 0; i < qp.coupled; ++i) worst = std::max(worst, double(std::fabs(p.U[0](i) - p.U[1](i))));
  return worst;
}

// The contract's cost ||C U||^2 + w_prev (U[0] - z_prev)^2, summed over branches, from the QP's
// 0.5 z'Pz + q'z, which drops the constant w_prev z_prev^2 per branch.
template <typename T>
long double contract_cost(const Qp<T>& qp, const PlanPair<T>& p, T w_prev, T z_prev) {
  long double f = 0;
  for (int j = 0; j < qp.branches(); ++j)
    f += static_cast<long double>(qp.branch_objective(p.U[j])) +
         static_cast<long double>(w_prev) * z_prev * z_prev;
  return f;
}


template <typename Formulation, typename T>
void check_translation(TailMode tail, T w_prev, std::uint64_t seed, double tol_row, double tol_cost,
                       int* feasible_cases) {
  auto params = cmpc_test::paper_params_x<T>(tail);
  params.w_prev = w_prev;
  cmpc_test::Random rng(seed);
  for (cmpc::Axis axis : {cmpc::Axis::X, cmpc::Axis::Y}) {
    Formulation f;
    CHECK(f.configure(params, cmpc::GaitParams<T>{}, axis) == cmpc::Status::Ok);
    const T omega = f.omega();
    for (int n = 0; n < 100; ++n) {
      const auto tc = cmpc_test::make_translation_case<Formulation, T, kN>(f, rng);
      CHECK(tc.status == cmpc::Status::Ok);
      const Qp<T>& qp = tc.qp;
      const T c = tc.c, z_prev = tc.z_prev;
      const std::string at = "tick " + std::to_string(tc.tick) + ", case " + std::to_string(n);
      for (int j = 0; j < qp.branches(); ++j) {
        const double scale = 1 + std::fabs(double(c)) + std::fabs(double(qp.rhs[j]));
        DOUBLES_EQUAL_TEXT(double(qp.rhs[j]) + double(c), double(tc.moved.rhs[j]), tol_row * scale, at.c_str());
        CHECK_TEXT(tc.terms.b[j] == tc.moved_terms.b[j], at.c_str());  // b depends on a_k only
      }
      CHECK(tc.moved.A == qp.A);
      CHECK(tc.moved.h0 == qp.h0);

      if (!tc.terms.feasibility.feasible) continue;
      ++*feasible_cases;
      const PlanPair<T> p = feasible_point(qp);
      const double scale = 1 + std::fabs(double(c)) + std::fabs(double(qp.rhs[0]));
      CHECK_TEXT(violation(qp, p) <= tol_row * scale, at.c_str());
      PlanPair<T> moved = p;
      for (int j = 0; j < 2; ++j) moved.U[j].array() += c;
      const double moved_violation = violation(tc.moved, moved);
      const long double cost = contract_cost(qp, p, w_prev, z_prev);
      const long double moved_cost = contract_cost(tc.moved, moved, w_prev, T(z_prev + c));
      if (tail == TailMode::Hold) {
        CHECK_TEXT(moved_violation <= tol_row * scale, at.c_str());
        DOUBLES_EQUAL_TEXT(double(cost), double(moved_cost), tol_cost * (1 + double(c) * double(c)), at.c_str());
      } else {
        // Truncated: the rows see only sum A_i = 1 - e^{-omega T_c} of the shift.
        const double miss = std::fabs(double(c)) * std::exp(-double(omega) * double(params.horizon_time));
        DOUBLES_EQUAL_TEXT(miss, moved_violation, tol_row * scale + 1e-3 * miss, at.c_str());
      }
    }
  }
}

template <typename T>
void check_all(double tol_row, double tol_cost) {
  int feasible_cases = 0;
  for (T w_prev : {T(0), T(0.5)}) {
    check_translation<cmpc::ContingencyMpc<T, kN, 1>, T>(TailMode::Hold, w_prev, 1, tol_row, tol_cost, &feasible_cases);
    check_translation<cmpc::ContingencyMpc<T, kN, 3>, T>(TailMode::Hold, w_prev, 2, tol_row, tol_cost, &feasible_cases);
    check_translation<cmpc::RegularMpc<T, kN>, T>(TailMode::Hold, w_prev, 3, tol_row, tol_cost, &feasible_cases);
  }
  CHECK(feasible_cases > 600);  // of 1200: the point construction must not be vacuous
}

}  // namespace

TEST_GROUP(TranslationInvariance){};

TEST(TranslationInvariance, HoldTailShiftsRowsAndKeepsCostDouble) { check_all<double>(1e-14, 1e-14); }
TEST(TranslationInvariance, HoldTailShiftsRowsAndKeepsCostFloat) { check_all<float>(2e-6, 1e-6); }

TEST(TranslationInvariance, TruncatedTailMissesTheShiftByItsLostWeight) {
  int feasible_cases = 0;
  check_translation<cmpc::ContingencyMpc<double, kN, 1>, double>(TailMode::Truncated, 0.0, 4, 1e-14, 1e-12,
                                                                 &feasible_cases);
  check_translation<cmpc::RegularMpc<double, kN>, double>(TailMode::Truncated, 0.0, 5, 1e-14, 1e-12,
                                                          &feasible_cases);
  CHECK(feasible_cases > 200);
}
