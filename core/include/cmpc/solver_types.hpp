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

template <typename T>
struct SolverSettings {
  // Cap on active-set changes; 0 means the solver's default, 4 x its variable capacity (800 for
  // NMax = 100). Campaigns of random narrow-box QPs at N = 100 needed up to 300.
  int max_iterations = 0;
  // A bound counts as violated above this (absolute, metres). Defaults suit double; float needs ~1e-6.
  T feasibility_tol = T(1e-11);
};

}  // namespace cmpc
