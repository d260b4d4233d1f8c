// The closed loop for a compile-time horizon N. Included by closed_loop_n<N>.cpp only.
#pragma once
#include <chrono>
#include <cmath>
#include <memory>
#include <stdexcept>

#include "cmpc_sim/closed_loop.hpp"
#include "cmpc_sim/lip_plant.hpp"

namespace cmpc::sim::detail {

// `solver` holds the solve of `qp` (null: no reference point is attached).
template <int N>
void copy_qp(const CondensedQp<double, N>& qp, std::int64_t k, double dt, Axis axis, ControllerKind id,
             bool fallback, const SolveResult<double>& solve, const DualActiveSetSolver<double, N>* solver,
             const QpSink& sink) {
  QpRecord r;
  r.k = k;
  r.t_k = static_cast<double>(k) * dt;
  r.axis = axis;
  r.controller = id;
  r.fallback = fallback;
  r.qp = qpio::describe(qp);
  if (solver && solve.status == SolveStatus::Optimal) {
    PrimalDual<double, N> pd;
    solver->primal_dual(pd);
    const int vars = qp.num_variables();
    r.x.assign(pd.z.data(), pd.z.data() + vars);
    if (qp.soft)
      for (int j = 0; j < qp.branches(); ++j) r.x.push_back(pd.slack[j]);
    r.objective = solve.objective;
  }
  sink(r);
}

// Phase 1: the controller, configured from `c` (heap: it holds its solver's whole workspace, too
// large for a thread's stack at N = 200). Throws with core's Status text when core refuses.
template <typename Controller>
std::unique_ptr<Controller> configured_controller(const SimConfig& c, const AxisControllerParams<double>& params,
                                                  Axis axis) {
  auto ctrl = std::make_unique<Controller>();
  SolverSettings<double> settings;
  settings.max_iterations = c.max_iterations;
  settings.feasibility_tol = c.feasibility_tol;
  const Status s = ctrl->configure(params, c.gait, axis, settings);
  if (s != Status::Ok) throw std::runtime_error(std::string("core refused the configuration: ") + to_string(s));
  return ctrl;
}

// Phase 2 of a tick, the outcome counters: tally_tick (closed_loop.hpp).

// Phase 3 of a tick: every QP solved goes to the sink (the hard one and, when used, the fallback).
template <int N, typename Controller>
void sink_tick_qps(const Controller& ctrl, const AxisTickOutput<double>& out, std::int64_t k, double dt, Axis axis,
                   ControllerKind id, const QpSink& sink) {
  if (out.fallback()) {
    // The hard QP the fallback replaced: the same problem without slacks, no reference point.
    CondensedQp<double, N> hard = ctrl.last_qp();
    hard.soft = false;
    hard.rho = 0.0;
    SolveResult<double> hard_solve = out.solve;
    hard_solve.status = out.hard_status;
    copy_qp<N>(hard, k, dt, axis, id, false, hard_solve, nullptr, sink);
  }
  copy_qp<N>(ctrl.last_qp(), k, dt, axis, id, out.fallback(), out.solve, &ctrl.solver(), sink);
}

// Phase 4 of a tick: its record.
template <typename Controller>
TickRecord tick_record(const Controller& ctrl, const AxisMeasurement<double>& m, const AxisTickOutput<double>& out,
                       double t, double solve_us) {
  TickRecord r;
  r.t = t;
  r.zmp = out.zmp;
  r.com = m.com;
  r.com_vel = m.com_vel;
  r.surface_acc = m.surface_acc;
  r.solve_us = solve_us;
  record_controller_output(r, ctrl, out);
  return r;
}

// Phase 5 of a tick: the predicted plans (Fig. 5) of an optimally solved tick.
template <int N, typename Controller>
PlanSnapshot plan_snapshot(const Controller& ctrl, const AxisTickOutput<double>& out, std::int64_t k, double t) {
  PlanSnapshot p;
  p.k = k;
  p.t_k = t;
  p.feasible = out.feasible();
  const auto& qp = ctrl.last_qp();
  const int branches = qp.branches();
  for (int i = 0; i < N; ++i) {
    p.upper.push_back(ctrl.solver().plan(0, i));
    if (branches == 2) p.lower.push_back(ctrl.solver().plan(1, i));
    p.region_lo.push_back(qp.lb(i));
    p.region_hi.push_back(qp.ub(i));
  }
  return p;
}

template <typename Controller, int N>
AxisRunResult run_with(const SimConfig& c, ControllerKind id, Axis axis, const SurfaceMotion& motion,
                       const AxisRunOptions& opt) {
  const AxisControllerParams<double> params = axis_params(c, axis, motion);
  const std::unique_ptr<Controller> ctrl = configured_controller<Controller>(c, params, axis);

  AxisRunResult res;
  res.controller = id;
  res.axis = axis;
  res.bounds = params.bounds;
  const double dt = c.dt();
  const double omega = ctrl->formulation().omega();
  const auto ticks = static_cast<std::int64_t>(std::llround(c.run_duration() / dt));
  if (opt.record_ticks) res.ticks.reserve(static_cast<std::size_t>(ticks));
  std::vector<std::int64_t> plan_ticks;
  for (double t : opt.plan_at) plan_ticks.push_back(static_cast<std::int64_t>(std::llround(t / dt)));

  PlantState x;  // COM at rest at the origin of S (contract section 5)
  for (std::int64_t k = 0; k < ticks; ++k) {
    const double t = static_cast<double>(k) * dt;
    AxisMeasurement<double> m;
    m.com = x.com;
    m.com_vel = x.com_vel;
    m.surface_acc = motion.acceleration(t);
    AxisTickOutput<double> out;
    const auto start = std::chrono::steady_clock::now();
    const Status ts = ctrl->tick(k, m, out);
    const auto stop = std::chrono::steady_clock::now();
    if (ts != Status::Ok) throw std::runtime_error(std::string("controller tick failed: ") + to_string(ts));

    const bool failing = tally_tick(out, k, t, res);
    if (opt.qp_sink) sink_tick_qps<N>(*ctrl, out, k, dt, axis, id, opt.qp_sink);
    if (opt.record_ticks) {
      const double solve_us = opt.timing ? std::chrono::duration<double, std::micro>(stop - start).count() : 0.0;
      res.ticks.push_back(tick_record(*ctrl, m, out, t, solve_us));
    }
    for (std::int64_t pk : plan_ticks)
      if (pk == k && out.solve.status == SolveStatus::Optimal) res.plans.push_back(plan_snapshot<N>(*ctrl, out, k, t));
    res.ticks_run = k + 1;
    if (failing && opt.stop_at_failure) break;
    x = integrate_tick(x, out.zmp, t, dt, c.substeps, omega, motion);
  }
  return res;
}

template <int N>
AxisRunResult run_axis_fixed(const SimConfig& c, ControllerKind controller, Axis axis, const SurfaceMotion& motion,
                             const AxisRunOptions& opt) {
  if (controller == ControllerKind::Regular) return run_with<RegularAxisController<double, N>, N>(c, controller, axis, motion, opt);
  AxisRunResult res;
  if (cmpc::tools::dispatch_coupled(c.n, [&](auto n) {
        res = run_with<ContingencyAxisController<double, N, decltype(n)::value>, N>(c, controller, axis, motion, opt);
      }))
    return res;
  throw std::runtime_error("unsupported contingency length n = " + std::to_string(c.n) + " (supported: 1.." +
                           std::to_string(kMaxCoupled) + ")");
}

}  // namespace cmpc::sim::detail

#define CMPC_SIM_INSTANTIATE_HORIZON(N)                                                                  \
  template cmpc::sim::AxisRunResult cmpc::sim::detail::run_axis_fixed<N>(                                \
      const cmpc::sim::SimConfig&, cmpc::sim::ControllerKind, cmpc::Axis, const cmpc::sim::SurfaceMotion&, \
      const cmpc::sim::AxisRunOptions&);
