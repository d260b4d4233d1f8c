#include "cmpc_sim/start_policy.hpp"

#include <cstdio>
#include <stdexcept>

#include "cmpc_sim/closed_loop.hpp"
#include "cmpc_sim/surface_motion.hpp"
#include "cmpc_tools/horizons.hpp"

namespace cmpc::sim {

namespace {

std::string num(double v, const char* f = "%.3g") {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

// "a_max 0.5 > 0.103 certifiable on x" for the first limit the bounds exceed, else the binding text.
std::string exceeded(const AxisStartCertificate<double>& c, const DisturbanceBounds<double>& b, Axis axis) {
  const char* name = axis == Axis::X ? "x" : "y";
  if (c.a_max.kind == LimitKind::Limited && b.a_max > c.a_max.value)
    return "a_max " + num(b.a_max) + " > " + num(c.a_max.value) + " certifiable on " + name;
  if (c.a_min.kind == LimitKind::Limited && b.a_min < c.a_min.value)
    return "a_min " + num(b.a_min) + " < " + num(c.a_min.value) + " certifiable on " + name;
  return std::string(to_string(c.verdict.binding)) + " condition fails on " + name;
}

}  // namespace

StartDecision decide_start(const SimConfig& c) {
  StartDecision d;
  d.policy = c.start.policy;
  d.T_init = c.gait.T_init;
  const char* why_not = nullptr;
  std::string reason;
  for (Axis axis : {Axis::X, Axis::Y}) {
    const SurfaceMotion motion(c.scenario, axis, c.run_duration() + c.T_c);
    const AxisControllerParams<double> p = axis_params(c, axis, motion);
    StartState<double> s;  // the plant starts at rest at the origin (contract section 5)
    s.surface_acc = motion.acceleration(0.0);
    AxisStartCertificate<double>& cert = d.cert[axis == Axis::X ? 0 : 1];
    Status st = Status::Ok;
    if (!cmpc::tools::dispatch_horizon(c.N, [&](auto N) {
          st = certify_axis_start<double, decltype(N)::value>(p, c.gait, axis, c.n, s, cert);
        }))
      throw std::runtime_error("unsupported horizon N = " + std::to_string(c.N));
    if (st != Status::Ok) throw std::runtime_error(std::string("core refused the configuration: ") + to_string(st));
    if (cert.wait.kind == WaitKind::Impossible) {
      if (!why_not) {
        why_not = "impossible";
        reason = exceeded(cert, p.bounds, axis) + (cert.wait.reason == ImpossibleReason::StartState
                                                       ? " (start state out of reach)"
                                                       : " with any initial double stance");
      }
    } else if (cert.wait.ticks > d.wait_ticks) {
      d.wait_ticks = cert.wait.ticks;
      if (!why_not) reason = exceeded(cert, p.bounds, axis);
    }
  }
  d.wait = d.wait_ticks * c.dt();
  if (why_not) {
    d.refused = c.start.policy != StartPolicy::None;
    d.text = "cannot start: " + reason;
    return d;
  }
  GaitParams<double> g = c.gait;
  g.T_init = c.gait.T_init + static_cast<double>(d.wait_ticks) * c.dt();  // as the certificate's scan
  if (d.wait_ticks == 0) {
    d.text = "can start now";
  } else if (c.start.policy == StartPolicy::Refuse) {
    d.refused = true;
    d.text = "cannot start: " + reason + " (certified after a wait of " + num(d.wait) + " s)";
  } else if (c.start.policy == StartPolicy::Wait && d.wait > c.start.max_wait + 1e-9 * c.dt()) {
    d.refused = true;
    d.text = "cannot start within max_wait " + num(c.start.max_wait) + " s: needs " + num(d.wait) + " s (" + reason + ")";
  } else {
    d.text = "can start in " + num(d.wait) + " s (" + reason + " with T_init = " + num(c.gait.T_init) + " s)";
    if (c.start.policy == StartPolicy::Wait) d.T_init = g.T_init;
  }
  if (c.start.policy == StartPolicy::None) d.refused = false;
  return d;
}

SimConfig started_config(const SimConfig& c, const StartDecision& d) {
  SimConfig s = c;
  s.start.policy = StartPolicy::None;
  if (d.policy == StartPolicy::Wait && !d.refused && d.wait_ticks > 0) {
    s.gait.T_init = d.T_init;
    if (s.duration > 0.0) s.duration += d.wait;
  }
  return s;
}

}  // namespace cmpc::sim
