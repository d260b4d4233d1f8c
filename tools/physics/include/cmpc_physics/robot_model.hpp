// The MuJoCo model of the physics check, built as MJCF text (no files): a deck on two slide joints
// driven by computed-force motors (a physical body, so that contact and friction carry the robot),
// with accelerometer sites; and a "LIP-like" legged robot of NAO's size standing on it through
// contact only: a torso carrying most of the mass (free joint) and one leg (monopod, stage 1) or two
// (biped, stage 2), each a 2-DOF hip (roll, pitch), a telescoping knee (slide joint), a 2-DOF ankle
// (pitch, roll) and a box foot. Every joint is a torque or force motor: the stabiliser
// (legged_plant.cpp) computes them.
#pragma once
#include <string>

#include "cmpc_physics/physics_config.hpp"

namespace cmpc::physics {

// Dimensions and masses (SI). The whole robot's COM stands at model.l (0.26 m) when the legs are at
// their rest length; the torso's height is chosen for that.
struct RobotGeometry {
  int legs = 2;
  double torso_mass = 4.6;   // kg (NAO: 5.2 kg in all)
  double thigh_mass = 0.05;  // kg per leg
  double shank_mass = 0.05;
  double foot_mass = 0.2;
  double torso_half[3] = {0.05, 0.08, 0.06};  // m, box half sizes
  double hip_y = 0.05;        // m, hips at +-hip_y (gait.s_y / 2; monopod: 0)
  double hip_below = 0.03;    // m, hips below the torso's centre
  double ankle_height = 0.03; // m, ankle above the sole
  double foot_half[3] = {0.08, 0.045, 0.01};
  double com_height = 0.26;   // m, target whole-robot COM height
  double torso_z = 0.0;       // m, torso centre height at rest (computed)
  double leg_rest = 0.0;      // m, hip to ankle at rest (computed)
  double total_mass() const { return torso_mass + legs * (thigh_mass + shank_mass + foot_mass); }
};

RobotGeometry robot_geometry(const PhysicsConfig& c);

// Names used by the plant: bodies "torso", "deck"; per leg i (0 = right, 1 = left; monopod: 0):
// joints "hip_roll<i>", "hip_pitch<i>", "knee<i>", "ankle_pitch<i>", "ankle_roll<i>", bodies
// "thigh<i>", "shank<i>", "foot<i>", geom "sole<i>"; one motor per joint with the joint's name;
// motors "deck_x", "deck_y"; accelerometers "accel<j>", j < plant.accel_count.
std::string robot_mjcf(const PhysicsConfig& c, const RobotGeometry& g);

}  // namespace cmpc::physics
