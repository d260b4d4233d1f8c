#include "cmpc_sim/closed_loop.hpp"

#include <stdexcept>

#include "cmpc_sim/run_cost.hpp"
#include "cmpc_sim/start_policy.hpp"

namespace cmpc::sim {

AxisControllerParams<double> axis_params(const SimConfig& c, Axis axis, const SurfaceMotion& motion) {
  AxisControllerParams<double> p;
  p.model.g = c.g;
  p.model.l = c.l;
  p.horizon_time = c.T_c;
  p.tail = c.tail;
  p.w_prev = c.w_prev;
  p.rho_scale = c.rho_scale;
  const AxisBoundsConfig& b = c.bounds(axis);
  p.bounds.a_min = b.a_min ? *b.a_min : motion.default_a_min();
  p.bounds.a_max = b.a_max ? *b.a_max : motion.default_a_max();
  p.bounds.j_min = b.j_min;
  p.bounds.j_max = b.j_max;
  return p;
}

AxisRunResult run_axis(const SimConfig& c, ControllerKind controller, Axis axis, const AxisRunOptions& opt) {
  if (c.start.policy != StartPolicy::None) {
    const StartDecision d = decide_start(c);
    if (d.refused) {
      AxisRunResult r;
      r.controller = controller;
      r.axis = axis;
      r.bounds = axis_params(c, axis, SurfaceMotion(c.scenario, axis, c.run_duration() + c.T_c)).bounds;
      r.failed = true;
      r.fail_tick = 0;
      r.fail_time = 0.0;
      r.start_refused = true;
      return r;
    }
    AxisRunResult r = run_axis(started_config(c, d), controller, axis, opt);
    r.start_wait = d.wait_ticks > 0 && d.policy == StartPolicy::Wait ? d.wait : 0.0;
    return r;
  }
  // Random knots beyond the run's end are never read by the plant; the controller sees a_k only.
  const SurfaceMotion motion(c.scenario, axis, c.run_duration() + c.T_c);
  check_core_accepts(c, axis, motion);
  AxisRunResult result;
  if (cmpc::tools::dispatch_horizon(c.N, [&](auto n) {
        result = detail::run_axis_fixed<decltype(n)::value>(c, controller, axis, motion, opt);
      }))
    return result;
  throw std::runtime_error("unsupported horizon N = " + std::to_string(c.N) + "; supported: " +
                           supported_horizons_text());
}

}  // namespace cmpc::sim
