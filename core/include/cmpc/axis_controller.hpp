// One axis's controller tick: assemble the QP, decide feasibility in closed form, solve, and fall
// back to the soft-stability QP when the hard one is infeasible (contract section 8). This is what
// the firmware loop and the simulator both run, so host runs exercise the flight code path.
#pragma once
#include <cstdint>

#include "cmpc/dual_active_set_solver.hpp"
#include "cmpc/mpc_formulation.hpp"

namespace cmpc {

// What one tick did. The numeric values are fixed: they travel in telemetry (status frames, CSVs).
enum class TickOutcome : std::uint8_t {
  HardSolved = 0,            // closed form feasible, hard QP solved Optimal: a nominal tick
  InfeasibleFallback = 1,    // closed form infeasible (contract section 8): soft fallback applied
  SolverFailedFallback = 2,  // closed form feasible but the hard solve did not end Optimal
                             // (hard_status says why): soft fallback applied
  CentreHeld = 3,            // the fallback did not end Optimal either: box centre of slice 0 held
};

constexpr const char* to_string(TickOutcome o) {
  switch (o) {
    case TickOutcome::HardSolved: return "hard_solved";
    case TickOutcome::InfeasibleFallback: return "infeasible_fallback";
    case TickOutcome::SolverFailedFallback: return "solver_failed_fallback";
    case TickOutcome::CentreHeld: return "centre_held";
  }
  return "unknown";
}

template <typename T>
struct AxisTickOutput {
  T zmp = T(0);  // ZMP command to hold over [t_k, t_k + dt), frame S, m
  TickOutcome outcome = TickOutcome::CentreHeld;
  // The hard QP's solve status: its own solve's, or Infeasible when the closed form ruled it out
  // (then no solve ran). Never overwritten by the fallback's.
  SolveStatus hard_status = SolveStatus::Infeasible;
  SolveResult<T> solve{};  // of the QP whose solution is applied (the fallback's when one ran)
  TickTerms<T> terms{};

  // The hard QP was feasible and solved optimally (the old `feasible` flag).
  bool feasible() const { return outcome == TickOutcome::HardSolved; }
  // The soft fallback ran (this tick counts as a failure of the controller, contract section 8).
  bool fallback() const { return outcome != TickOutcome::HardSolved; }
};

// Monotonic counters of one axis controller: never decremented (not even by reset() or
// configure()), readable at any time. Invariant: ticks == hard-solved ticks + closed_form_infeasible
// + hard solves that failed; centre_holds <= ticks.
struct AxisCounters {
  std::uint64_t ticks = 0;                   // tick() calls that returned Ok
  std::uint64_t bound_violations = 0;        // ticks with a_k outside [a_min, a_max] (not clamped)
  std::uint64_t non_finite_rejected = 0;     // tick() calls refused with Status::NonFiniteInput
  std::uint64_t closed_form_infeasible = 0;  // ticks the closed form ruled infeasible
  std::uint64_t solver_failures = 0;         // solves (hard or fallback) not ending Optimal
  std::uint64_t iteration_cap_hits = 0;      // solves ending SolveStatus::IterationLimit
  std::uint64_t centre_holds = 0;            // ticks with TickOutcome::CentreHeld
};

// Where the first solve after reset() starts.
enum class StartFrom : std::uint8_t { UndisturbedPlan, Cold };

// Formulation is ContingencyMpc<T, N, n> or RegularMpc<T, N>.
template <typename Formulation, typename T, int N>
class AxisControllerT {
 public:
  static constexpr int kHorizon = N;
  using Scalar = T;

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

  // Back to tick 0: z_prev is the region centre at t = 0. By default the next solve starts from
  // the undisturbed plan's active set, solved here (a cold solve, at start-up rather than in a
  // tick): the plan the gait alone implies, CoM at rest over that centre and the surface still
  // (its soft fallback where the closed form rules the hard plan out, as tick 0 would solve it).
  // StartFrom::Cold leaves tick 0 a cold solve (what the benchmarks' cold figures measure).
  void reset(StartFrom from = StartFrom::UndisturbedPlan) {
    z_prev_ = formulation_.configured() ? formulation_.initial_zmp() : T(0);
    have_previous_ = false;
    primed_ = false;
    if (from != StartFrom::UndisturbedPlan || !formulation_.configured()) return;
    AxisMeasurement<T> rest;
    rest.com = z_prev_;
    TickTerms<T> terms;
    if (formulation_.assemble(0, rest, z_prev_, qp_, terms) != Status::Ok) return;
    if (!terms.feasibility.feasible) formulation_.make_fallback(qp_);  // as tick 0 would
    primed_ = solver_.solve(qp_, WarmStart::Cold).status == SolveStatus::Optimal;
  }

  // Tick k at t_k = k dt.
  // Contract: no allocation, no exception, bounded time. Worst case: one assembly (O(N) box and
  // weight fill plus the closed-form feasibility, O(N)) and at most two solves (the hard QP, then
  // the soft fallback), each at most settings().max_iterations active-set changes of O(N) work.
  // On Ok, `out` says what was commanded (see TickOutcome); command out.zmp in every outcome.
  // On a Status other than Ok (NotConfigured, NonFiniteInput) `out`, z_prev and the warm start are
  // untouched: the caller has no new command and should hold its previous setpoint, or the
  // current region's centre (formulation().region_centre) if it has none it trusts.
  [[nodiscard]] Status tick(std::int64_t k, const AxisMeasurement<T>& m, AxisTickOutput<T>& out) {
    if (!configured_) return Status::NotConfigured;
    TickTerms<T> terms;
    return solve_tick(formulation_.assemble(k, m, z_prev_, qp_, terms), terms, out);
  }

  // The same tick with the boxes from a planner's footstep queue instead of the configured gait
  // (contract section 12). The warm start carries over from whichever queue the last tick used.
  template <int Capacity>
  [[nodiscard]] Status tick(std::int64_t k, const FootstepQueue<T, Capacity>& queue,
                            const AxisMeasurement<T>& m, AxisTickOutput<T>& out) {
    if (!configured_) return Status::NotConfigured;
    TickTerms<T> terms;
    return solve_tick(formulation_.assemble(k, queue, m, z_prev_, qp_, terms), terms, out);
  }

  // Would tick k's boxes from `queue` leave the hard QP feasible from m (section 8's closed form)?
  // A re-plan's check (contract section 12): it assembles into the controller's own QP, which the
  // next tick assembles anew, so it costs one assembly and no memory. On Ok `feasible` says it; on
  // an error (NotConfigured, NonFiniteInput) `feasible` is false. z_prev and the warm start stay.
  template <int Capacity>
  [[nodiscard]] Status feasible_with(std::int64_t k, const FootstepQueue<T, Capacity>& queue,
                                     const AxisMeasurement<T>& m, bool& feasible) {
    feasible = false;
    if (!configured_) return Status::NotConfigured;
    TickTerms<T> terms;
    const Status s = formulation_.assemble(k, queue, m, z_prev_, qp_, terms);
    feasible = s == Status::Ok && terms.feasibility.feasible;
    return s;
  }

  const AxisCounters& counters() const { return counters_; }
  const Formulation& formulation() const { return formulation_; }
  const DualActiveSetSolver<T, N>& solver() const { return solver_; }
  const CondensedQp<T, N>& last_qp() const { return qp_; }
  T previous_zmp() const { return z_prev_; }

 private:
  // The rest of a tick once qp_ is assembled (status s of the assembly, terms its telemetry).
  [[nodiscard]] Status solve_tick(Status s, const TickTerms<T>& terms, AxisTickOutput<T>& out) {
    if (s != Status::Ok) {
      if (s == Status::NonFiniteInput) ++counters_.non_finite_rejected;
      return s;
    }
    AxisTickOutput<T> o;
    o.terms = terms;
    const WarmStart warm = have_previous_ ? WarmStart::Shifted
                           : primed_      ? WarmStart::Unshifted
                                          : WarmStart::Cold;
    primed_ = false;
    if (terms.feasibility.feasible) {
      o.solve = solver_.solve(qp_, warm);
      o.hard_status = o.solve.status;
      o.outcome = o.solve.status == SolveStatus::Optimal ? TickOutcome::HardSolved
                                                         : TickOutcome::SolverFailedFallback;
      count_solve(o.solve.status);
    } else {
      o.hard_status = SolveStatus::Infeasible;
      o.outcome = TickOutcome::InfeasibleFallback;
      ++counters_.closed_form_infeasible;
    }
    if (o.outcome != TickOutcome::HardSolved) {
      formulation_.make_fallback(qp_);
      // Along a run of infeasible ticks the solver still holds the previous tick's active set (no
      // hard solve ran since): the fallback starts from it, shifted.
      const bool hard_ran = terms.feasibility.feasible;
      o.solve = solver_.solve(qp_, hard_ran ? WarmStart::Cold : warm);
      count_solve(o.solve.status);
      if (o.solve.status != SolveStatus::Optimal) o.outcome = TickOutcome::CentreHeld;
    }
    if (o.solve.status == SolveStatus::Optimal) {
      o.zmp = solver_.zmp_command();
    } else {
      // Not even the fallback solved: hold the region's centre, the only command known safe for
      // the boxes.
      o.zmp = (qp_.lb(0) + qp_.ub(0)) / T(2);
      ++counters_.centre_holds;
    }
    ++counters_.ticks;
    if (terms.bound_violation) ++counters_.bound_violations;
    z_prev_ = o.zmp;
    have_previous_ = o.solve.status == SolveStatus::Optimal;  // hard or fallback: the next warm start
    out = o;
    return Status::Ok;
  }

  Formulation formulation_{};
  DualActiveSetSolver<T, N> solver_{};
  CondensedQp<T, N> qp_{};
  T z_prev_ = T(0);
  bool have_previous_ = false;
  bool primed_ = false;  // the solver holds the undisturbed plan's active set for tick 0 (reset)
  bool configured_ = false;
  AxisCounters counters_{};

  // A hard solve ending Infeasible after the closed form said feasible (a tolerance edge) counts:
  // the solver did not deliver what the closed form promised.
  void count_solve(SolveStatus st) {
    if (st == SolveStatus::Optimal) return;
    ++counters_.solver_failures;
    if (st == SolveStatus::IterationLimit) ++counters_.iteration_cap_hits;
  }
};

template <typename T, int N, int n = 1>
using ContingencyAxisController = AxisControllerT<ContingencyMpc<T, N, n>, T, N>;
template <typename T, int N>
using RegularAxisController = AxisControllerT<RegularMpc<T, N>, T, N>;

}  // namespace cmpc
