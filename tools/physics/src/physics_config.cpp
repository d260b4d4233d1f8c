#include "cmpc_physics/physics_config.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <utility>

namespace cmpc::physics {

namespace {

double parse_number(const std::string& key, const std::string& v, double lo, double hi) {
  errno = 0;
  char* end = nullptr;
  const double d = std::strtod(v.c_str(), &end);
  if (v.empty() || *end != '\0' || errno != 0 || !std::isfinite(d))
    throw sim::ConfigError(key, "expected a finite number, got '" + v + "'");
  if (d < lo || d > hi)
    throw sim::ConfigError(key, "out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]: " + v);
  return d;
}

struct NumberKey {
  const char* name;
  double PhysicsOptions::*field;
  double lo, hi;
};

// Ranges: what the model and the engine stay meaningful over (MuJoCo's contact needs solref >= 2 dt,
// checked below; a sole of 4 cm to 40 cm; limits that can still be told from normal walking).
constexpr NumberKey kNumberKeys[] = {
    {"physics.dt", &PhysicsOptions::dt, 1e-4, 0.01},
    {"physics.solref", &PhysicsOptions::solref, 2e-4, 0.1},
    {"physics.friction", &PhysicsOptions::friction, 0.05, 5.0},
    {"physics.foot_x", &PhysicsOptions::foot_x, 0.04, 0.4},
    {"physics.foot_y", &PhysicsOptions::foot_y, 0.03, 0.3},
    {"physics.sole_use", &PhysicsOptions::sole_use, 0.1, 1.0},
    {"physics.tilt_limit", &PhysicsOptions::tilt_limit, 0.01, 3.2},
    {"physics.slip_limit", &PhysicsOptions::slip_limit, 0.001, 0.5},
    {"physics.drop_limit", &PhysicsOptions::drop_limit, 0.005, 0.25},
    {"physics.fall_tail", &PhysicsOptions::fall_tail, 0.0, 5.0},
    {"physics.height_hz", &PhysicsOptions::height_hz, 0.5, 50.0},
    {"physics.torso_hz", &PhysicsOptions::torso_hz, 0.5, 50.0},
    {"physics.swing_hz", &PhysicsOptions::swing_hz, 1.0, 100.0},
    {"physics.swing_height", &PhysicsOptions::swing_height, 0.0, 0.1},
    {"physics.push_x", &PhysicsOptions::push_x, -1000.0, 1000.0},
    {"physics.push_y", &PhysicsOptions::push_y, -1000.0, 1000.0},
    {"physics.push_start", &PhysicsOptions::push_start, 0.0, 1e4},
    {"physics.push_duration", &PhysicsOptions::push_duration, 0.0, 1e4},
};

}  // namespace

const char* to_string(RobotModel m) { return m == RobotModel::Monopod ? "monopod" : "biped"; }

PhysicsConfig load_physics_config(const std::string& file, const std::vector<std::string>& sets) {
  std::vector<std::string> host_sets;
  std::vector<std::pair<std::string, std::string>> own;
  for (const std::string& s : sets) {
    if (s.rfind("physics.", 0) != 0) {
      host_sets.push_back(s);
      continue;
    }
    const std::size_t eq = s.find('=');
    if (eq == std::string::npos) throw sim::ConfigError(s, "expected key=value");
    own.emplace_back(s.substr(0, eq), s.substr(eq + 1));
  }
  PhysicsConfig c;
  c.host = sil::load_host_config(file, host_sets);
  // No planner node runs beside the MuJoCo plant: a planner scenario is refused, not ignored.
  if (c.host.has_planner())
    throw sim::ConfigError("planner.scenario", "cmpc-physics walks the configured gait; planner scenarios run in cmpc-sil and cmpc-plant");
  PhysicsOptions& p = c.phys;
  for (const auto& [key, v] : own) {
    if (key == "physics.model") {
      if (v == "monopod") p.model = RobotModel::Monopod;
      else if (v == "biped") p.model = RobotModel::Biped;
      else throw sim::ConfigError(key, "expected monopod or biped, got '" + v + "'");
      continue;
    }
    bool known = false;
    for (const NumberKey& k : kNumberKeys)
      if (key == k.name) {
        p.*k.field = parse_number(key, v, k.lo, k.hi);
        known = true;
      }
    if (!known) throw sim::ConfigError(key, "unknown key (see --help-config)");
  }
  if (p.solref < 2.0 * p.dt) throw sim::ConfigError("physics.solref", "must be at least 2 physics.dt (MuJoCo's contact)");
  const double ratio = c.host.sim.dt() / p.dt;
  const long n = std::lround(ratio);
  if (n < 1 || std::fabs(ratio - static_cast<double>(n)) > 1e-9 * ratio)
    throw sim::ConfigError("physics.dt", "the controller period T_c / N = " + std::to_string(c.host.sim.dt()) +
                                             " s must be a whole multiple of it");
  c.steps_per_tick = static_cast<int>(n);
  return c;
}

std::string physics_keys_help() {
  std::string s =
      "physics.model (monopod | biped, default biped): stage 1 (one leg on one sole) or the stepping biped\n";
  s += "physics.dt (s, 0.001), physics.solref (s, contact time constant, 0.004), physics.friction (1.0)\n";
  s += "physics.foot_x, physics.foot_y (m, sole size, 0.16 x 0.09), physics.sole_use (fraction of the half-sole, 0.95)\n";
  s += "physics.tilt_limit (rad, 0.2), physics.slip_limit (m, 0.02), physics.drop_limit (m, 0.05): the physical failure\n";
  s += "physics.fall_tail (s simulated after a physical failure, 0.2)\n";
  s += "physics.height_hz (4), physics.torso_hz (8), physics.swing_hz (25), physics.swing_height (m, 0.02): the stabiliser\n";
  s += "physics.push_x, physics.push_y (N on the torso), physics.push_start, physics.push_duration (s)\n";
  return s;
}

}  // namespace cmpc::physics
