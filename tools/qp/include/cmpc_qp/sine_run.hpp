// A small built-in closed-loop run of the paper's sine scenario (contract section 9) with core's C1
// axis controller and an RK4 LIP plant (section 7), so the QP tool and the benchmarks have a
// realistic tick sequence without the simulator. The simulator (tools/sim) is the reference run;
// this one exists so that bench/ and `cmpc-qp gen --sine` depend on core only.
#pragma once
#include "cmpc_tools/lip_plant.hpp"
#include <cmath>
#include <cstdint>

#include "cmpc/axis_controller.hpp"

namespace cmpc::qpio {

struct SineAxis {
  Axis axis = Axis::X;
  double amplitude = 0.04;  // m/s^2: a(t) = -amplitude sin(angular (t - start)), t >= start
  double angular = 6.28;    // rad/s
  double start = 0.4;       // s
  double jerk = 1.0;        // controller's jerk bound, m/s^3
  double acc(double t) const { return t >= start ? -amplitude * std::sin(angular * (t - start)) : 0.0; }
};

// The paper's values: x: 0.04 m/s^2, 6.28 rad/s, j = 1; y: 0.22 m/s^2, 10.47 rad/s, j = 2.
inline SineAxis paper_sine(Axis a) {
  SineAxis s;
  s.axis = a;
  if (a == Axis::Y) {
    s.amplitude = 0.22;
    s.angular = 10.47;
    s.jerk = 2.0;
  }
  return s;
}

template <typename T>
AxisControllerParams<T> sine_params(const SineAxis& s) {
  AxisControllerParams<T> p;
  p.horizon_time = T(1);
  p.tail = TailMode::Hold;
  p.w_prev = T(0);
  p.bounds.a_min = T(-s.amplitude);
  p.bounds.a_max = T(s.amplitude);
  p.bounds.j_min = T(-s.jerk);
  p.bounds.j_max = T(s.jerk);
  return p;
}

// One tick as measured (double), enough to re-run assembly and solve later.
struct SineTick {
  std::int64_t k = 0;
  double t = 0.0;
  AxisMeasurement<double> m{};
  double z_prev = 0.0;
};

struct NoHook {
  void operator()(std::int64_t) const {}
};

// Runs C1 (horizon N, n = 1, double) for the paper's 7 steps (1.3 s). For every tick calls
// before_tick(k) right before the controller's tick and, right after it,
// on_tick(const SineTick&, const CondensedQp<double, N>& solved_qp, const AxisTickOutput<double>&)
// (so the pair can bracket exactly one tick, e.g. for instruction counts). The controller is passed
// in so the caller decides where it lives. False if a tick fails to run.
template <int N, typename OnTick, typename BeforeTick = NoHook>
bool run_sine(const SineAxis& s, ContingencyAxisController<double, N>& ctrl, OnTick&& on_tick,
              BeforeTick&& before_tick = NoHook{}) {
  const GaitParams<double> gait{};
  if (ctrl.configure(sine_params<double>(s), gait, s.axis) != Status::Ok) return false;
  const double dt = ctrl.formulation().dt();
  const double omega = ctrl.formulation().omega();
  const double duration = ctrl.formulation().plan().walk_duration();
  const auto ticks = static_cast<std::int64_t>(std::llround(duration / dt));
  double x = 0.0, v = 0.0;  // COM at rest at the origin of S
  for (std::int64_t k = 0; k < ticks; ++k) {
    SineTick tick;
    tick.k = k;
    tick.t = static_cast<double>(k) * dt;
    tick.m.com = x;
    tick.m.com_vel = v;
    tick.m.surface_acc = s.acc(tick.t);
    tick.z_prev = ctrl.previous_zmp();
    AxisTickOutput<double> out;
    before_tick(k);
    const Status st = ctrl.tick(k, tick.m, out);
    on_tick(tick, ctrl.last_qp(), out);
    if (st != Status::Ok) return false;
    // Plant: the tools' RK4 LIP (section 7), ZMP held, 10 sub-steps.
    const cmpc::tools::PlantState next =
        cmpc::tools::integrate_tick({x, v}, out.zmp, tick.t, dt, 10, omega, [&](double t) { return s.acc(t); });
    x = next.com;
    v = next.com_vel;
  }
  return true;
}

}  // namespace cmpc::qpio
