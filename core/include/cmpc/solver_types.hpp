// Result and settings types of the tick QP solver.
#pragma once
#include <cstdint>

namespace cmpc {

enum class SolveStatus : std::uint8_t {
  Optimal = 0,       // KKT conditions hold to the settings' tolerances
  Infeasible,        // no point satisfies boxes and (hard) stability rows; agrees with feasibility.hpp
  IterationLimit,    // cap reached; primal() holds the last dual-feasible iterate (not primal feasible)
  InvalidProblem,    // the QP description failed validate()
  NumericalFailure,  // a pivot or step that should be positive was not; primal() is unspecified
};

constexpr const char* to_string(SolveStatus s) {
  switch (s) {
    case SolveStatus::Optimal: return "optimal";
    case SolveStatus::Infeasible: return "infeasible";
    case SolveStatus::IterationLimit: return "iteration_limit";
    case SolveStatus::InvalidProblem: return "invalid_problem";
    case SolveStatus::NumericalFailure: return "numerical_failure";
  }
  return "unknown";
}

enum class WarmStart : std::uint8_t {
  Cold,       // start from the equality-constrained minimum with no bound active
  Shifted,    // start from the previous solve's active set moved one slice earlier (next tick)
  Unshifted,  // start from the previous solve's active set as it is (same tick, e.g. re-solve)
};

template <typename T>
struct KktResiduals {
  T stationarity = T(0);     // || P z + q + Aeq' lambda - mu ||_inf (mu: bound multipliers)
  T primal = T(0);           // max(|Aeq z - beq|_inf, bound violation)
  T complementarity = T(0);  // max_i |mu_i| * distance of z_i to the bound mu_i acts on
  T dual_sign = T(0);        // largest multiplier of the wrong sign
  T max() const {
    T m = stationarity;
    if (primal > m) m = primal;
    if (complementarity > m) m = complementarity;
    if (dual_sign > m) m = dual_sign;
    return m;
  }
};

template <typename T>
struct SolveResult {
  SolveStatus status = SolveStatus::InvalidProblem;
  int iterations = 0;  // active-set changes (adds + drops)
  T objective = T(0);  // 0.5 z'Pz + q'z (+ rho sum s_j^2 when soft)
  KktResiduals<T> kkt{};
};

// The one source of the default feasibility tolerance per scalar type, used by the bare solver and
// by AxisControllerT::configure alike (both default-construct SolverSettings<T>). A bound counts as
// violated above it (absolute, metres). Double resolves ~1e-16 relative on plans of ~0.1 m, so
// 1e-11 is far above its rounding; float's epsilon is 6e-8 and a plan's rounding reaches ~1e-6
// (long sums of A_i U_i), so a tolerance below that would chase rounding noise.
template <typename T>
constexpr T default_feasibility_tol() {
  return sizeof(T) >= 8 ? T(1e-11) : T(5e-6);
}

template <typename T>
struct SolverSettings {
  // Cap on active-set changes; 0 means the solver's default,
  // DualActiveSetSolver::default_iteration_cap(kind, N, n) (a function of the run-time horizon).
  int max_iterations = 0;
  T feasibility_tol = default_feasibility_tol<T>();
};

}  // namespace cmpc
