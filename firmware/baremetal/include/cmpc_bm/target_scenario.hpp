// The surface-acceleration profiles of the paper's sine and random scenarios (contract section 9)
// in fixed storage, for the bare-metal image. Same formulas, same defaults and the same splitmix64
// knot sequence as the simulator's SurfaceMotion (tools/sim/src/surface_motion.cpp), which keeps
// its knots in a std::vector; a run's a(t) is therefore the host's bit for bit (up to libm's sin).
#pragma once
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "cmpc/zmp_region_plan.hpp"
#include "cmpc_tools/splitmix64.hpp"

namespace cmpc::bm {

enum class Scenario { Sine, Random };
inline const char* to_string(Scenario s) { return s == Scenario::Sine ? "sine" : "random"; }

class TargetSurfaceMotion {
 public:
  static constexpr int kMaxKnots = 64;  // random: (run + look-ahead) / knot_dt + 2 = 22 for the paper's run

  // The simulator's defaults (config/paper.toml). Returns false when `horizon_end` needs more
  // knots than kMaxKnots.
  [[nodiscard]] bool configure(Scenario s, Axis axis, double horizon_end) {
    kind_ = s;
    const bool x = axis == Axis::X;
    count_ = 0;
    if (s == Scenario::Sine) {
      start_ = 0.4;
      amp_ = x ? 0.04 : 0.22;
      omega_ = x ? 6.28 : 10.47;
      bound_ = std::fabs(amp_);
      return true;
    }
    start_ = 0.3;
    knot_dt_ = 0.1;
    bound_ = x ? 0.5 : 0.75;
    const std::uint64_t seed = 1;
    cmpc::tools::SplitMix64 rng(x ? seed : seed + 1);
    const double lo = -bound_, hi = bound_;
    const double span = horizon_end - start_;
    const long count = span > 0.0 ? static_cast<long>(std::ceil(span / knot_dt_)) + 2 : 1;
    if (count > kMaxKnots) return false;
    knots_[0] = 0.0;
    for (long j = 1; j < count; ++j) knots_[j] = lo + (hi - lo) * rng.uniform();
    count_ = static_cast<int>(count);
    return true;
  }

  double acceleration(double t) const {
    if (kind_ == Scenario::Sine) return t < start_ ? 0.0 : -amp_ * std::sin(omega_ * (t - start_));
    if (t < start_) return 0.0;
    const double s = (t - start_) / knot_dt_;
    const auto j = static_cast<std::size_t>(std::floor(s));
    if (j + 1 >= static_cast<std::size_t>(count_)) return knots_[count_ - 1];
    const double frac = s - static_cast<double>(j);
    return knots_[j] + (knots_[j + 1] - knots_[j]) * frac;
  }
  double operator()(double t) const { return acceleration(t); }

  double bound() const { return bound_; }

 private:
  Scenario kind_ = Scenario::Sine;
  double start_ = 0.0, amp_ = 0.0, omega_ = 0.0, knot_dt_ = 0.1, bound_ = 0.0;
  double knots_[kMaxKnots] = {};
  int count_ = 0;
};

}  // namespace cmpc::bm
