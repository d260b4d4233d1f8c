// The condensed QP of one tick and one axis, as the solver consumes it (contract section 6).
//
// Decision: C1 (contingency) z = [U_u; U_l], 2N values; C2 (regular) z = U, N values.
//   minimise  0.5 z' P z + q' z
//   P  = per branch  diff_weight * C'C + h0 * e_0 e_0'       (C: (N-1) x N first difference)
//   q  = per branch  q0 * e_0
//   s.t.  U_u[i] = U_l[i], i < coupled                       (C1 only: contingency coupling)
//         A' U_j = rhs[j]   for each branch j                 (stability, rhs = xi - b_j)
//         lb <= U_j <= ub   elementwise, the same box for every branch
// With soft = true (the fallback of contract section 8) each stability row gets a slack s_j with
// cost rho * s_j^2: A' U_j + s_j = rhs[j]; boxes stay hard.
// The core fills it with diff_weight = 2, h0 = 2 w_prev, q0 = -2 w_prev z_prev (the constant
// w_prev z_prev^2 is dropped), so 0.5 z'Pz + q'z + const is exactly the contract's cost.
#pragma once
#include <Eigen/Core>

#include "cmpc/numeric.hpp"
#include "cmpc/status.hpp"

namespace cmpc {

enum class ControllerKind : unsigned char {
  Contingency,  // C1: CMPC, two branches
  Regular,      // C2: intrinsically stable MPC, one branch
};

// The one name of each controller, in configs, files and reports: "c1" or "c2".
constexpr const char* to_string(ControllerKind k) { return k == ControllerKind::Contingency ? "c1" : "c2"; }

template <typename T, int NMax>
struct CondensedQp {
  static_assert(NMax >= 1, "horizon capacity must be positive");
  using Vec = Eigen::Matrix<T, NMax, 1>;

  ControllerKind kind = ControllerKind::Contingency;
  int horizon = NMax;  // N at run time, 1 <= horizon <= NMax
  int coupled = 1;     // n, C1: 1 <= n <= N; ignored for C2
  T diff_weight = T(2);
  T h0 = T(0);
  T q0 = T(0);
  Vec A = Vec::Zero();   // stability weights, A(i) > 0
  T rhs[2] = {T(0), T(0)};
  Vec lb = Vec::Zero();
  Vec ub = Vec::Zero();
  bool soft = false;
  T rho = T(0);

  int branches() const { return kind == ControllerKind::Contingency ? 2 : 1; }
  int num_variables() const { return branches() * horizon; }
  int num_equalities() const {
    return kind == ControllerKind::Contingency ? coupled + 2 : 1;
  }

  // Invariants every producer must keep and every consumer may rely on.
  [[nodiscard]] Status validate() const {
    if (horizon < 1 || horizon > NMax) return Status::InvalidProblem;
    if (kind == ControllerKind::Contingency && (coupled < 1 || coupled > horizon))
      return Status::InvalidProblem;
    if (!is_finite(diff_weight) || !(diff_weight > T(0)) || !is_finite(h0) || h0 < T(0) ||
        !is_finite(q0))
      return Status::InvalidProblem;
    for (int j = 0; j < branches(); ++j)
      if (!is_finite(rhs[j])) return Status::InvalidProblem;
    for (int i = 0; i < horizon; ++i) {
      if (!is_finite(A(i)) || !(A(i) > T(0))) return Status::InvalidProblem;
      if (!is_finite(lb(i)) || !is_finite(ub(i)) || lb(i) > ub(i)) return Status::InvalidProblem;
    }
    if (soft && (!is_finite(rho) || !(rho > T(0)))) return Status::InvalidProblem;
    return Status::Ok;
  }

  // 0.5 z'Pz + q'z for one branch's plan U (length horizon).
  template <typename V>
  T branch_objective(const V& U) const {
    T f = T(0);
    for (int i = 0; i + 1 < horizon; ++i) {
      const T d = U(i + 1) - U(i);
      f += T(0.5) * diff_weight * d * d;
    }
    f += T(0.5) * h0 * U(0) * U(0) + q0 * U(0);
    return f;
  }
};

}  // namespace cmpc
