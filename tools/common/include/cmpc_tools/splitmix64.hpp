// splitmix64 (Steele, Lea, Flood 2014): the generator of the `random` scenario (contract section 9)
// and of every randomised test campaign. Its outputs are part of the scenario's definition and make
// a failing instance reproducible from its seed alone, so it is written out here rather than taken
// from <random>, whose distributions are not specified bit for bit.
#pragma once
#include <cmath>
#include <cstdint>

namespace cmpc::tools {

class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : state_(seed) {}

  std::uint64_t next() {
    state_ += 0x9e3779b97f4a7c15ULL;
    std::uint64_t z = state_;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }

  // u = (next() >> 11) * 2^-53: the top 53 bits as a double in [0, 1), exactly (the contract's u).
  double unit() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  double uniform() { return unit(); }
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

}  // namespace cmpc::tools
