// Closed-form feasibility of the tick's QP (contract section 8). Every A_i > 0, so A'U over a box
// ranges over [sum A_i lo_i, sum A_i hi_i]; for C1 the coupled first n elements are shared by both
// branches and only their common sum S = sum_{i<n} A_i U[i] matters.
#pragma once
#include "cmpc/condensed_qp.hpp"

namespace cmpc {

template <typename T>
struct FeasibilityReport {
  bool feasible = false;
  // Signed slack of the tightest interval: >= 0 feasible, < 0 infeasible; in metres of DCM.
  T margin = T(0);
};

// C1's interval test: S = sum_{i<n} A_i U[i] must lie in [s_lo, s_hi] and in
// [rhs_j - t_hi, rhs_j - t_lo] for both branches; the margin is that intersection's width (< 0:
// empty). Shared with the start certificate (start_certificate.hpp) so both decide alike.
template <typename T>
T contingency_margin(T s_lo, T s_hi, T t_lo, T t_hi, T rhs_u, T rhs_l) {
  T lo = s_lo, hi = s_hi;
  const T rhs[2] = {rhs_u, rhs_l};
  for (int j = 0; j < 2; ++j) {
    const T a = rhs[j] - t_hi, b = rhs[j] - t_lo;
    if (a > lo) lo = a;
    if (b < hi) hi = b;
  }
  return hi - lo;
}

template <typename T, int NMax>
FeasibilityReport<T> check_feasibility(const CondensedQp<T, NMax>& qp) {
  FeasibilityReport<T> r;
  const int N = qp.horizon;
  if (qp.soft) {  // slack absorbs any violation; boxes are non-empty by validate()
    r.feasible = true;
    r.margin = T(0);
    return r;
  }
  if (qp.kind == ControllerKind::Regular) {
    T lo = T(0), hi = T(0);
    for (int i = 0; i < N; ++i) {
      lo += qp.A(i) * qp.lb(i);
      hi += qp.A(i) * qp.ub(i);
    }
    const T m1 = qp.rhs[0] - lo, m2 = hi - qp.rhs[0];
    r.margin = m1 < m2 ? m1 : m2;
    r.feasible = r.margin >= T(0);
    return r;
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
  r.margin = contingency_margin(s_lo, s_hi, t_lo, t_hi, qp.rhs[0], qp.rhs[1]);
  r.feasible = r.margin >= T(0);
  return r;
}

}  // namespace cmpc
