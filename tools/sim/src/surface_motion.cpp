#include "cmpc_sim/surface_motion.hpp"

#include "cmpc_sim/sim_config.hpp"

namespace cmpc::sim {

const char* to_string(ScenarioKind k) {
  switch (k) {
    case ScenarioKind::None: return "none";
    case ScenarioKind::Sine: return "sine";
    case ScenarioKind::Random: return "random";
    case ScenarioKind::Margin: return "margin";
  }
  return "unknown";
}

SurfaceMotion::SurfaceMotion(const ScenarioConfig& sc, Axis axis, double horizon_end)
    : profile_(tools::axis_profile(sc, axis)) {
  if (profile_.kind != ScenarioKind::Random) return;
  const double wanted = tools::random_knot_count(profile_, horizon_end);
  if (!(wanted <= kMaxKnots)) throw ConfigError("scenario.knot_dt", "gives too many knots for the run");
  const long count = static_cast<long>(wanted);
  knots_.reserve(static_cast<std::size_t>(count));
  tools::generate_random_knots(profile_, count, [this](double v) { knots_.push_back(v); });
}

}  // namespace cmpc::sim
