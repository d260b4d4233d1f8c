// The surface-acceleration profiles of the scenarios (contract section 9), per axis, in m/s^2.
#pragma once
#include <cstdint>
#include <vector>

#include "cmpc/zmp_region_plan.hpp"

namespace cmpc::sim {

enum class ScenarioKind { None, Sine, Random, Margin };

const char* to_string(ScenarioKind k);

struct SineScenario {
  double start = 0.4;      // s; a = 0 before
  double x_amp = 0.04;     // m/s^2
  double x_omega = 6.28;   // rad/s
  double y_amp = 0.22;
  double y_omega = 10.47;
};

struct RandomScenario {
  double start = 0.3;      // s; the first knot, value 0
  double knot_dt = 0.1;    // s
  std::uint64_t seed = 1;  // x uses seed, y uses seed + 1
  double x_bound = 0.5;    // knots uniform in [-x_bound, x_bound], m/s^2
  double y_bound = 0.75;
};

struct MarginScenario {
  Axis axis = Axis::X;  // the one axis that moves
  double A = 0.005;     // surface position amplitude, m
  double f = 1.25;      // Hz
  double start = 0.0;   // s; x_s = A sin(2 pi f (t - start)) from `start`, 0 before (phase vs the gait)
  double acc_amplitude() const;  // A (2 pi f)^2
};

struct ScenarioConfig {
  ScenarioKind kind = ScenarioKind::Sine;
  SineScenario sine{};
  RandomScenario random{};
  MarginScenario margin{};
};

// a(t) of one axis. Random knots are generated up to `horizon_end` (the run's end plus the
// controller's look-ahead is plenty; the profile holds its last knot value beyond it).
class SurfaceMotion {
 public:
  SurfaceMotion(const ScenarioConfig& scenario, Axis axis, double horizon_end);

  double acceleration(double t) const;
  double operator()(double t) const { return acceleration(t); }

  // The scenario's own bounds [a_min, a_max] of this axis (contract sections 3 and 9).
  double default_a_min() const { return -bound_; }
  double default_a_max() const { return bound_; }

  const std::vector<double>& knots() const { return knots_; }

 private:
  ScenarioKind kind_;
  double start_ = 0.0;
  double amp_ = 0.0;
  double omega_ = 0.0;
  double knot_dt_ = 0.1;
  double bound_ = 0.0;
  std::vector<double> knots_;  // random: value at start + j knot_dt
};

}  // namespace cmpc::sim
