// The surface-acceleration profiles of the scenarios (contract section 9), per axis, in m/s^2: the
// simulator's view of tools/common's one definition (cmpc_tools/surface_profile.hpp, which the
// bare-metal test images evaluate too), with the random knots in a vector of any length.
#pragma once
#include <cstdint>
#include <vector>

#include "cmpc/zmp_region_plan.hpp"
#include "cmpc_tools/surface_profile.hpp"

namespace cmpc::sim {

using tools::MarginScenario;
using tools::RandomScenario;
using tools::ScenarioConfig;
using tools::ScenarioKind;
using tools::SineScenario;

const char* to_string(ScenarioKind k);

// a(t) of one axis. Random knots are generated up to `horizon_end` (the run's end plus the
// controller's look-ahead is plenty; the profile holds its last knot value beyond it).
class SurfaceMotion {
 public:
  SurfaceMotion(const ScenarioConfig& scenario, Axis axis, double horizon_end);

  double acceleration(double t) const {
    return tools::profile_acceleration(profile_, knots_.data(), knots_.size(), t);
  }
  double operator()(double t) const { return acceleration(t); }

  // The scenario's own bounds [a_min, a_max] of this axis (contract sections 3 and 9).
  double default_a_min() const { return -profile_.bound; }
  double default_a_max() const { return profile_.bound; }

  const std::vector<double>& knots() const { return knots_; }

 private:
  tools::AxisProfile profile_;
  std::vector<double> knots_;  // random: value at start + j knot_dt
};

}  // namespace cmpc::sim
