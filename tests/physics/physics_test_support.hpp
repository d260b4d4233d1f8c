// Helpers of the physics suites: the paper's config with overrides and one quiet physics run.
#pragma once
#include <string>
#include <vector>

#include "cmpc_physics/physics_run.hpp"

namespace cmpc_physics_test {

// Stage 1 stands on one sole, so its gait steps in place: the plan's 2 x 2 cm regions then stay on
// the 16 x 9 cm sole (footholds at y = +-0.02 m, x = 0).
inline const std::vector<std::string> kMonopod = {"physics.model=monopod", "gait.s_x=0", "gait.s_y=0.04"};

inline cmpc::physics::PhysicsConfig config(std::vector<std::string> sets, const std::vector<std::string>& base = {}) {
  sets.insert(sets.begin(), base.begin(), base.end());
  return cmpc::physics::load_physics_config(CMPC_PAPER_CONFIG, sets);
}

inline cmpc::physics::PhysicsRunResult run_once(const cmpc::physics::PhysicsConfig& c, cmpc::sim::ControllerKind id,
                                                bool record = true) {
  cmpc::physics::PhysicsRunOptions o;
  o.record = record;
  return cmpc::physics::run_physics(c, id, o);
}

}  // namespace cmpc_physics_test
