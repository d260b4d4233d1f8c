// One axis of one controller driven through one scenario in closed loop: every tick measures the
// plant exactly (contract section 7), runs core's AxisController tick, and integrates the plant over
// the tick with the commanded ZMP held. The controller is core's code, unchanged.
#pragma once
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "cmpc_qp/qp_text_format.hpp"
#include "cmpc/axis_controller.hpp"
#include "cmpc_sim/sim_config.hpp"
#include "cmpc_sim/surface_motion.hpp"

namespace cmpc::sim {

inline const char* axis_name(Axis a) { return a == Axis::X ? "x" : "y"; }

struct TickRecord {
  double t = 0.0;            // t_k, s
  double zmp = 0.0;          // applied ZMP, m (frame S)
  double com = 0.0;          // measured at t_k
  double com_vel = 0.0;
  double dcm = 0.0;
  double surface_acc = 0.0;  // a_k
  bool feasible = false;     // hard QP feasible and solved optimally
  bool fallback = false;
  TickOutcome outcome = TickOutcome::CentreHeld;  // core's outcome (feasible/fallback derive from it)
  bool closed_form_feasible = false;  // contract section 8's closed form, before any solve
  SolveStatus status = SolveStatus::InvalidProblem;
  int iterations = 0;
  double solve_us = 0.0;     // wall time of the controller tick (assembly + solve [+ fallback]), us
  double feasibility_margin = 0.0;  // m of DCM, >= 0 feasible
  double b_u = 0.0, b_l = 0.0;      // C2: b in both
  double region_lo = 0.0, region_hi = 0.0;  // the box of slice 0
  double kkt = 0.0;          // largest KKT residual the solver reported
  bool bound_violation = false;
};

// The predicted plans of one tick (Fig. 5). C2 fills `upper` only.
struct PlanSnapshot {
  std::int64_t k = 0;
  double t_k = 0.0;
  bool feasible = false;  // false: this is the fallback's plan
  std::vector<double> upper, lower, region_lo, region_hi;
};

// A QP of one tick in horizon-erased form, for --dump-qp.
struct QpRecord {
  std::int64_t k = 0;
  double t_k = 0.0;
  Axis axis = Axis::X;
  ControllerKind controller = ControllerKind::Contingency;
  bool fallback = false;
  qpio::CondensedDescription qp;
  // The solver's optimum in the expanded layout (z, then the slacks when soft), empty when the
  // solve did not end Optimal; objective of it.
  std::vector<double> x;
  double objective = 0.0;
};
using QpSink = std::function<void(const QpRecord&)>;

struct AxisRunOptions {
  bool record_ticks = true;       // false: only the outcome (sweeps)
  bool stop_at_failure = false;   // true: end the run at the first failing tick
  bool timing = true;             // false: solve_us = 0, so outputs are byte-identical across runs
  std::vector<double> plan_at;    // times t_k whose plans are kept (nearest tick)
  QpSink qp_sink;                 // every QP solved (the hard one and, when used, the fallback)
};

struct AxisRunResult {
  ControllerKind controller = ControllerKind::Contingency;
  Axis axis = Axis::X;
  DisturbanceBounds<double> bounds{};
  std::int64_t ticks_run = 0;
  bool failed = false;
  std::int64_t fail_tick = -1;
  double fail_time = 0.0;
  int fallback_ticks = 0;
  // Ticks where the closed form said feasible but the solver did not return Optimal, and the
  // reverse: either one means the solver and contract section 8 disagree.
  int solver_disagreements = 0;
  int unsolved_ticks = 0;  // not even the fallback returned Optimal
  int outcome_ticks[4] = {0, 0, 0, 0};  // ticks per TickOutcome, indexed by its numeric value
  std::vector<TickRecord> ticks;
  std::vector<PlanSnapshot> plans;
  // The start policy (config [start], contract section 11.4); with policy none both stay as here.
  bool start_refused = false;  // the certificate refused the start: no tick ran, failed at t = 0
  double start_wait = 0.0;     // s of extra initial double stance the run walked
};

// The pieces of a tick's bookkeeping that the simulator's closed loop and tools/sil's lock-step run
// share: the outcome counters and the controller's side of the tick record.

// Counts the tick's outcome into `res`. True when the tick fails (the fallback ran).
inline bool tally_tick(const AxisTickOutput<double>& out, std::int64_t k, double t, AxisRunResult& res) {
  const bool closed_form = out.terms.feasibility.feasible;
  if (closed_form != out.feasible()) ++res.solver_disagreements;
  if (out.solve.status != SolveStatus::Optimal) ++res.unsolved_ticks;
  if (out.fallback()) ++res.fallback_ticks;
  ++res.outcome_ticks[static_cast<int>(out.outcome)];
  const bool failing = out.fallback();
  if (failing && !res.failed) {
    res.failed = true;
    res.fail_tick = k;
    res.fail_time = t;
  }
  return failing;
}

// Fills what the controller decided (everything but t, zmp, the measurement and solve_us).
template <typename Controller>
void record_controller_output(TickRecord& r, const Controller& ctrl, const AxisTickOutput<double>& out) {
  r.dcm = out.terms.dcm;
  r.feasible = out.feasible();
  r.fallback = out.fallback();
  r.outcome = out.outcome;
  r.closed_form_feasible = out.terms.feasibility.feasible;
  r.status = out.solve.status;
  r.iterations = out.solve.iterations;
  r.feasibility_margin = out.terms.feasibility.margin;
  r.b_u = out.terms.b[0];
  r.b_l = out.terms.b[1];
  r.region_lo = ctrl.last_qp().lb(0);
  r.region_hi = ctrl.last_qp().ub(0);
  r.kkt = out.solve.kkt.max();
  r.bound_violation = out.terms.bound_violation;
}

// The controller parameters of one axis: contract values from the config, bounds resolved against
// the scenario (see sim_config.hpp).
AxisControllerParams<double> axis_params(const SimConfig& c, Axis axis, const SurfaceMotion& motion);

// Runs one axis. Throws std::runtime_error when core refuses the configuration (the message carries
// core's Status text); a config that passed load_config() does not. With a start policy other than
// none the run starts as start_policy.hpp decides: refused (no tick, failed at t = 0) or with the
// initial double stance extended by the certified wait.
AxisRunResult run_axis(const SimConfig& c, ControllerKind controller, Axis axis, const AxisRunOptions& opt);

namespace detail {
// Horizon-specific entry points, one translation unit each (closed_loop_n*.cpp).
template <int N>
AxisRunResult run_axis_fixed(const SimConfig& c, ControllerKind controller, Axis axis,
                             const SurfaceMotion& motion, const AxisRunOptions& opt);
}  // namespace detail

}  // namespace cmpc::sim
