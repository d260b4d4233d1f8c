#include "cmpc_sim/surface_motion.hpp"

#include <cmath>

#include "cmpc_sim/sim_config.hpp"
#include "cmpc_sim/splitmix64.hpp"

namespace cmpc::sim {

namespace {
constexpr double kTwoPi = 6.283185307179586476925286766559;
}

const char* to_string(ScenarioKind k) {
  switch (k) {
    case ScenarioKind::None: return "none";
    case ScenarioKind::Sine: return "sine";
    case ScenarioKind::Random: return "random";
    case ScenarioKind::Margin: return "margin";
  }
  return "unknown";
}

double MarginScenario::acc_amplitude() const { return A * (kTwoPi * f) * (kTwoPi * f); }

SurfaceMotion::SurfaceMotion(const ScenarioConfig& sc, Axis axis, double horizon_end)
    : kind_(sc.kind) {
  const bool x = axis == Axis::X;
  switch (kind_) {
    case ScenarioKind::None: break;
    case ScenarioKind::Sine:
      start_ = sc.sine.start;
      amp_ = x ? sc.sine.x_amp : sc.sine.y_amp;
      omega_ = x ? sc.sine.x_omega : sc.sine.y_omega;
      bound_ = std::fabs(amp_);
      break;
    case ScenarioKind::Random: {
      start_ = sc.random.start;
      knot_dt_ = sc.random.knot_dt;
      bound_ = x ? sc.random.x_bound : sc.random.y_bound;
      SplitMix64 rng(x ? sc.random.seed : sc.random.seed + 1);
      const double lo = -bound_, hi = bound_;
      const double span = horizon_end - start_;
      // Counted in double first: a tiny knot_dt must be refused, not overflow the conversion.
      const double wanted = span > 0.0 ? std::ceil(span / knot_dt_) + 2.0 : 1.0;
      if (!(wanted <= kMaxKnots)) throw ConfigError("scenario.knot_dt", "gives too many knots for the run");
      const long count = static_cast<long>(wanted);
      knots_.reserve(static_cast<std::size_t>(count));
      knots_.push_back(0.0);
      for (long j = 1; j < count; ++j) knots_.push_back(lo + (hi - lo) * rng.uniform());
      break;
    }
    case ScenarioKind::Margin:
      if (sc.margin.axis == axis) {
        amp_ = sc.margin.acc_amplitude();
        omega_ = kTwoPi * sc.margin.f;
        start_ = sc.margin.start;
        bound_ = amp_;
      }
      break;
  }
}

double SurfaceMotion::acceleration(double t) const {
  switch (kind_) {
    case ScenarioKind::None: return 0.0;
    case ScenarioKind::Sine:
      return t < start_ ? 0.0 : -amp_ * std::sin(omega_ * (t - start_));
    case ScenarioKind::Random: {
      if (t < start_) return 0.0;
      const double s = (t - start_) / knot_dt_;
      const auto j = static_cast<std::size_t>(std::floor(s));
      if (j + 1 >= knots_.size()) return knots_.back();
      const double frac = s - static_cast<double>(j);
      return knots_[j] + (knots_[j + 1] - knots_[j]) * frac;
    }
    case ScenarioKind::Margin:
      // x_s = A sin(2 pi f (t - t0)) from t0 (contract: t0 = 0), so a = -A (2 pi f)^2 sin(2 pi f (t - t0)).
      return t < start_ ? 0.0 : -amp_ * std::sin(omega_ * (t - start_));
  }
  return 0.0;
}

}  // namespace cmpc::sim
