// The surface-acceleration profiles of the study's scenarios (docs/formulation.md section 9), per
// axis, in m/s^2: the one definition the simulator (tools/sim's SurfaceMotion, knots in a vector)
// and the bare-metal test images (FixedSurfaceMotion below, knots in fixed storage) both evaluate,
// so a target run's a(t) is the host's bit for bit (up to libm's sin). The scenario structs' defaults
// are the paper's values (config/paper.toml writes the same as a file). Header-only, no heap, no
// exceptions: it compiles for the Cortex-M images.
#pragma once
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "cmpc/zmp_region_plan.hpp"
#include "cmpc_tools/splitmix64.hpp"

namespace cmpc::tools {

enum class ScenarioKind { None, Sine, Random, Margin };

inline constexpr double kTwoPi = 6.283185307179586476925286766559;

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
  double acc_amplitude() const { return A * (kTwoPi * f) * (kTwoPi * f); }  // A (2 pi f)^2
};

struct ScenarioConfig {
  ScenarioKind kind = ScenarioKind::Sine;
  SineScenario sine{};
  RandomScenario random{};
  MarginScenario margin{};
};

// One axis of a scenario, resolved: what a(t) needs besides the random knots.
struct AxisProfile {
  ScenarioKind kind = ScenarioKind::None;
  double start = 0.0, amp = 0.0, omega = 0.0, knot_dt = 0.1;
  double bound = 0.0;       // the scenario's own bound: a(t) stays in [-bound, bound]
  std::uint64_t seed = 0;   // random: the axis's splitmix64 seed
};

inline AxisProfile axis_profile(const ScenarioConfig& sc, Axis axis) {
  const bool x = axis == Axis::X;
  AxisProfile p;
  p.kind = sc.kind;
  switch (sc.kind) {
    case ScenarioKind::None: break;
    case ScenarioKind::Sine:
      p.start = sc.sine.start;
      p.amp = x ? sc.sine.x_amp : sc.sine.y_amp;
      p.omega = x ? sc.sine.x_omega : sc.sine.y_omega;
      p.bound = std::fabs(p.amp);
      break;
    case ScenarioKind::Random:
      p.start = sc.random.start;
      p.knot_dt = sc.random.knot_dt;
      p.bound = x ? sc.random.x_bound : sc.random.y_bound;
      p.seed = x ? sc.random.seed : sc.random.seed + 1;
      break;
    case ScenarioKind::Margin:
      if (sc.margin.axis == axis) {
        p.amp = sc.margin.acc_amplitude();
        p.omega = kTwoPi * sc.margin.f;
        p.start = sc.margin.start;
        p.bound = p.amp;
      }
      break;
  }
  return p;
}

// Random knots up to `horizon_end` (the profile holds its last knot beyond): counted in double, so
// that a tiny knot_dt is refused by the caller instead of overflowing a conversion.
inline double random_knot_count(const AxisProfile& p, double horizon_end) {
  const double span = horizon_end - p.start;
  return span > 0.0 ? std::ceil(span / p.knot_dt) + 2.0 : 1.0;
}

// Knot j at start + j knot_dt: 0 for j = 0, then uniform in [-bound, bound] from splitmix64(seed).
template <typename Sink>
void generate_random_knots(const AxisProfile& p, long count, Sink push) {
  SplitMix64 rng(p.seed);
  const double lo = -p.bound, hi = p.bound;
  push(0.0);
  for (long j = 1; j < count; ++j) push(lo + (hi - lo) * rng.uniform());
}

// a(t) of one axis; `knots` (count of them) only for the random scenario.
inline double profile_acceleration(const AxisProfile& p, const double* knots, std::size_t count, double t) {
  switch (p.kind) {
    case ScenarioKind::None: return 0.0;
    case ScenarioKind::Sine:
    // Margin: x_s = A sin(2 pi f (t - t0)) from t0, so a = -A (2 pi f)^2 sin(2 pi f (t - t0)).
    case ScenarioKind::Margin:
      return t < p.start ? 0.0 : -p.amp * std::sin(p.omega * (t - p.start));
    case ScenarioKind::Random: {
      if (t < p.start) return 0.0;
      const double s = (t - p.start) / p.knot_dt;
      const auto j = static_cast<std::size_t>(std::floor(s));
      if (j + 1 >= count) return knots[count - 1];
      const double frac = s - static_cast<double>(j);
      return knots[j] + (knots[j + 1] - knots[j]) * frac;
    }
  }
  return 0.0;
}

// A profile in fixed storage (the bare-metal test images): configure() is false when the run
// needs more than kMaxKnots knots.
template <int kMaxKnots>
class FixedSurfaceMotion {
 public:
  [[nodiscard]] bool configure(const ScenarioConfig& sc, Axis axis, double horizon_end) {
    p_ = axis_profile(sc, axis);
    count_ = 0;
    if (p_.kind != ScenarioKind::Random) return true;
    const double wanted = random_knot_count(p_, horizon_end);
    if (!(wanted <= kMaxKnots)) return false;
    generate_random_knots(p_, static_cast<long>(wanted), [this](double v) { knots_[count_++] = v; });
    return true;
  }
  double acceleration(double t) const { return profile_acceleration(p_, knots_, count_, t); }
  double operator()(double t) const { return acceleration(t); }
  double bound() const { return p_.bound; }

 private:
  AxisProfile p_{};
  double knots_[kMaxKnots] = {};
  std::size_t count_ = 0;
};

}  // namespace cmpc::tools
