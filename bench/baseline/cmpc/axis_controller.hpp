// BENCHMARK BASELINE ONLY: the solver as of commit 603b3cf (before issue 13), built beside the
// current one by bench/CMakeLists.txt so that scripts/bench.sh shows before/after in one run.
// Never included by the library, the tools or the tests.
// One axis's controller tick: assemble the QP, decide feasibility in closed form, solve, and fall
// back to the soft-stability QP when the hard one is infeasible (contract section 8). This is what
// the firmware loop and the simulator both run, so host runs exercise the flight code path.
#pragma once
#include <cstdint>

#include "cmpc/dual_active_set_solver.hpp"
#include "cmpc/mpc_formulation.hpp"

namespace cmpc {

// Bench shim: the current core's reset() argument.
enum class StartFrom : std::uint8_t { UndisturbedPlan, Cold };

template <typename T>
struct AxisTickOutput {
  T zmp = T(0);              // ZMP command to hold over [t_k, t_k + dt), frame S, m
  bool feasible = false;     // the hard QP was feasible (closed form) and solved optimally
  bool fallback = false;     // the soft fallback produced `zmp` (this tick counts as a failure)
  SolveResult<T> solve{};    // of the QP whose solution is applied
  TickTerms<T> terms{};
};

// Formulation is ContingencyMpc<T, N, n> or RegularMpc<T, N>.
template <typename Formulation, typename T, int N>
class AxisControllerT {
 public:
  [[nodiscard]] Status configure(const AxisControllerParams<T>& p, const GaitParams<T>& gait,
                                 Axis axis, const SolverSettings<T>& settings = SolverSettings<T>{}) {
    configured_ = false;
    const Status s = formulation_.configure(p, gait, axis);
    if (s != Status::Ok) return s;
    solver_.settings() = settings;
    reset();
    configured_ = true;
    return Status::Ok;
  }

  // Back to tick 0: z_prev is the region centre at t = 0, the next solve starts cold.
  // Bench shim (the API of the current core; the baseline always starts tick 0 cold).
  void reset(StartFrom) { reset(); }
  void reset() {
    z_prev_ = formulation_.configured() ? formulation_.initial_zmp() : T(0);
    have_previous_ = false;
  }

  // Tick k at t_k = k dt. On a Status other than Ok, `out` is untouched and z_prev is unchanged.
  [[nodiscard]] Status tick(std::int64_t k, const AxisMeasurement<T>& m, AxisTickOutput<T>& out) {
    if (!configured_) return Status::NotConfigured;
    TickTerms<T> terms;
    const Status s = formulation_.assemble(k, m, z_prev_, qp_, terms);
    if (s != Status::Ok) return s;
    AxisTickOutput<T> o;
    o.terms = terms;
    const WarmStart warm = have_previous_ ? WarmStart::Shifted : WarmStart::Cold;
    if (terms.feasibility.feasible) {
      o.solve = solver_.solve(qp_, warm);
      o.feasible = o.solve.status == SolveStatus::Optimal;
    }
    if (!o.feasible) {
      formulation_.make_fallback(qp_);
      o.solve = solver_.solve(qp_, WarmStart::Cold);
      o.fallback = true;
    }
    if (o.solve.status == SolveStatus::Optimal) {
      o.zmp = solver_.zmp_command();
    } else {
      // Not even the fallback solved: hold the region's centre, the only command known safe for
      // the boxes. Reported through solve.status.
      o.zmp = (qp_.lb(0) + qp_.ub(0)) / T(2);
    }
    z_prev_ = o.zmp;
    have_previous_ = o.solve.status == SolveStatus::Optimal && !o.fallback;
    out = o;
    return Status::Ok;
  }

  const Formulation& formulation() const { return formulation_; }
  const DualActiveSetSolver<T, N>& solver() const { return solver_; }
  const CondensedQp<T, N>& last_qp() const { return qp_; }
  T previous_zmp() const { return z_prev_; }

 private:
  Formulation formulation_{};
  DualActiveSetSolver<T, N> solver_{};
  CondensedQp<T, N> qp_{};
  T z_prev_ = T(0);
  bool have_previous_ = false;
  bool configured_ = false;
};

template <typename T, int N, int n = 1>
using ContingencyAxisController = AxisControllerT<ContingencyMpc<T, N, n>, T, N>;
template <typename T, int N>
using RegularAxisController = AxisControllerT<RegularMpc<T, N>, T, N>;

}  // namespace cmpc
