// The simulated plant (docs/formulation.md section 7), shared by cmpc-sim and cmpc-qp gen --sine: the LIP of section 1 in the surface frame S,
//   xdd_c = omega^2 (x_c - x_z) - a(t),
// integrated over one control tick by classical RK4 with a fixed number of sub-steps, the ZMP held
// constant over the tick and the true surface acceleration a(t) evaluated at every stage's time.
#pragma once

namespace cmpc::tools {

struct PlantState {
  double com = 0.0;      // x_c, m (frame S)
  double com_vel = 0.0;  // xd_c, m/s
};

// Advances `s` from t0 to t0 + dt. `surface_acc(t)` returns a(t) in m/s^2.
template <typename SurfaceAcc>
PlantState integrate_tick(PlantState s, double zmp, double t0, double dt, int substeps,
                          double omega, const SurfaceAcc& surface_acc) {
  const double w2 = omega * omega;
  const double h = dt / substeps;
  auto acc = [&](double t, double x) { return w2 * (x - zmp) - surface_acc(t); };
  for (int j = 0; j < substeps; ++j) {
    // Stage times from the tick start, so that the last sub-step ends at t0 + dt to rounding.
    const double t = t0 + j * h;
    const double x = s.com, v = s.com_vel;
    const double k1x = v, k1v = acc(t, x);
    const double k2x = v + 0.5 * h * k1v, k2v = acc(t + 0.5 * h, x + 0.5 * h * k1x);
    const double k3x = v + 0.5 * h * k2v, k3v = acc(t + 0.5 * h, x + 0.5 * h * k2x);
    const double k4x = v + h * k3v, k4v = acc(t + h, x + h * k3x);
    s.com = x + h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
    s.com_vel = v + h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
  }
  return s;
}

}  // namespace cmpc::tools
