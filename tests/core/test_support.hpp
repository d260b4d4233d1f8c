// Helpers shared by the core suites: a reproducible random source and the paper's parameters.
#pragma once
#include <cmath>
#include <cstdint>

#include "cmpc/mpc_formulation.hpp"

namespace cmpc_test {

// splitmix64: the same stream on every platform, unlike std:: distributions, so a failing
// instance can be reproduced from its seed and index alone.
class Random {
 public:
  explicit Random(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  // Uniform in [0, 1).
  double unit() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * unit(); }
  // Log-uniform in [lo, hi], lo > 0: spreads samples over orders of magnitude.
  double log_uniform(double lo, double hi) { return std::exp(uniform(std::log(lo), std::log(hi))); }
  int integer(int lo, int hi) {  // inclusive
    return lo + static_cast<int>(next() % static_cast<std::uint64_t>(hi - lo + 1));
  }
  bool chance(double p) { return unit() < p; }

 private:
  std::uint64_t state_;
};

// The paper's x-axis controller parameters (contract sections 1-4): NAO, T_c = 1 s, j = +-1 m/s^3,
// the sine scenario's bounds.
template <typename T>
cmpc::AxisControllerParams<T> paper_params_x(cmpc::TailMode tail = cmpc::TailMode::Hold) {
  cmpc::AxisControllerParams<T> p;
  p.model.g = T(9.81);
  p.model.l = T(0.26);
  p.horizon_time = T(1);
  p.tail = tail;
  p.w_prev = T(0);
  p.bounds.a_min = T(-0.04);
  p.bounds.a_max = T(0.04);
  p.bounds.j_min = T(-1);
  p.bounds.j_max = T(1);
  return p;
}

}  // namespace cmpc_test
