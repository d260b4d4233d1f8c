// Random instances of the tick-QP family (contract sections 4-6 and 8), for the solver campaign,
// `cmpc-qp gen` and comparisons with other solvers. Every instance is a pure function of its own
// 64-bit seed, so a failing instance is reproduced from (campaign seed, index) alone.
#pragma once
#include <cstdint>
#include <string>

#include "cmpc_qp/qp_text_format.hpp"

namespace cmpc::qpio {

// splitmix64: the same stream on every platform (std:: distributions are not specified bit for bit).
class SplitMix {
 public:
  explicit SplitMix(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double unit() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }  // [0, 1)
  double uniform(double lo, double hi) { return lo + (hi - lo) * unit(); }
  double log_uniform(double lo, double hi);
  int integer(int lo, int hi) {  // inclusive
    return lo + static_cast<int>(next() % static_cast<std::uint64_t>(hi - lo + 1));
  }
  bool chance(double p) { return unit() < p; }

 private:
  std::uint64_t state_;
};

// Seed of instance `index` of a campaign: decorrelated from its neighbours.
std::uint64_t instance_seed(std::uint64_t campaign_seed, std::uint64_t index);

struct FamilyOptions {
  int horizon_min = 3;
  int horizon_max = 100;     // <= 1024
  int coupled_max = 3;       // n drawn in 1..min(coupled_max, N)
  double p_contingency = 0.7;  // C1, else C2
  double p_footstep = 0.6;   // boxes of a random ZmpRegionPlan at a random tick, else random boxes
  double p_infeasible = 0.2;
  double p_soft = 0.1;       // the fallback (slack) form
  double p_w_prev = 0.5;     // w_prev > 0 (h0 = 2 w_prev, q0 = -2 w_prev z_prev)
  // Hard instances keep |closed-form margin| >= boundary_margin * scale (scale: the magnitude of the
  // boxes and of the reachable interval), so that every verdict is decided well away from rounding.
  double boundary_margin = 1e-7;
};

struct FamilyInstance {
  CondensedDescription qp;
  bool hard_feasible = false;  // closed form (feasibility.hpp) of the hard version
  double margin = 0.0;         // its signed margin, m of DCM
  std::string label;           // what was drawn, for failure reports
};

FamilyInstance generate_instance(std::uint64_t seed, const FamilyOptions& options);

}  // namespace cmpc::qpio
