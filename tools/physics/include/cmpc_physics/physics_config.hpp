// The configuration of cmpc-physics: the host configuration of cmpc-sil (the simulator's TOML and
// --set keys, firmware.* and plant.*; tools/sil's host_config.hpp) plus physics.* keys, given only
// with --set, for the MuJoCo plant: the robot, the contact model, the stabiliser and the physical
// failure criterion. Errors are sim::ConfigError naming the key.
#pragma once
#include <string>
#include <vector>

#include "cmpc_sil/host_config.hpp"

namespace cmpc::physics {

enum class RobotModel { Monopod, Biped };
const char* to_string(RobotModel m);

struct PhysicsOptions {
  RobotModel model = RobotModel::Biped;
  double dt = 0.001;        // s, physics step (the controller's period must be a multiple)
  double solref = 0.004;    // s, contact time constant (MuJoCo needs >= 2 dt; its default 0.02 rocks the foot ~1 deg)
  double friction = 1.0;    // sliding friction coefficient, foot on deck
  double foot_x = 0.16;     // m, sole length (NAO: about 16 x 9 cm)
  double foot_y = 0.09;     // m, sole width
  double sole_use = 0.95;   // the stabiliser puts a foot's COP at most this fraction of the half-sole from its centre
  // Physical failure (contract of the study; docs/formulation.md section 10).
  double tilt_limit = 0.2;  // rad, a foot's sole tilted from the deck plane beyond it: tipped
  double slip_limit = 0.02; // m, a stance foot moved on the deck beyond it since it landed: slipped
  double drop_limit = 0.05; // m, the COM below l - drop_limit: fallen
  double fall_tail = 0.2;   // s simulated after the first physical failure (figures), then the run ends
  // Stabiliser.
  double height_hz = 4.0;   // COM height loop (vertical force), natural frequency
  double torso_hz = 8.0;    // torso attitude loop (hip torques)
  double swing_hz = 25.0;   // swing-leg joint loop
  double swing_height = 0.02;  // m, swing foot apex above the deck
  // A push on the torso (tests): force (N) on x and y from push_start for push_duration seconds.
  double push_x = 0.0, push_y = 0.0, push_start = 0.0, push_duration = 0.0;
};

struct PhysicsConfig {
  sil::HostConfig host;
  PhysicsOptions phys;
  int steps_per_tick = 10;  // controller period / physics dt
};

// Loads the host configuration (sil::load_host_config) with the physics.* keys taken out of `sets`
// and applied here. Throws sim::ConfigError.
PhysicsConfig load_physics_config(const std::string& file, const std::vector<std::string>& sets);
std::string physics_keys_help();

}  // namespace cmpc::physics
