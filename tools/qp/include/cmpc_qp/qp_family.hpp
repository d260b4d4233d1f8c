// Random instances of the tick-QP family (contract sections 4-6 and 8), for the solver campaign,
// `cmpc-qp gen` and comparisons with other solvers. Every instance is a pure function of its own
// 64-bit seed, so a failing instance is reproduced from (campaign seed, index) alone.
#pragma once
#include <cstdint>
#include <string>

#include "cmpc_qp/qp_text_format.hpp"
#include "cmpc_tools/splitmix64.hpp"

namespace cmpc::qpio {

using SplitMix = cmpc::tools::SplitMix64;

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
