// The MuJoCo plant of the physics check: the deck driven with the scenario's surface acceleration,
// the robot of robot_model.hpp on it, and the low-level stabiliser that realises a commanded ZMP
// through the stance ankles (docs/formulation.md section 10):
//
//  * the whole-robot moment balance about the commanded ZMP P (the bodies' weights and inertial
//    forces in the deck frame, the stance feet at rest, the swing leg's planned acceleration, the
//    torso's attitude loop) gives the force F the stance legs carry; its vertical part holds the
//    COM at model.l;
//  * the ground force is split between the stance feet (single stance: all on one; double stance:
//    shares that move with the plan's region, so that each foot's COP stays inside its sole);
//  * each stance foot's own moment balance about its COP gives its ankle torque, the leg's balance
//    its hip torque, and the knee carries F along the leg;
//  * the swing foot follows a minimum-jerk path in the deck frame from where it lifted off to the
//    plan's foothold, with a smooth apex, and lands with zero velocity relative to the deck
//    (joint PD on the leg's closed-form inverse kinematics, plus MuJoCo's bias forces).
//
// Stance is contact, never a weld. The COP is measured from mj_contactForce on the soles. The
// physical failure criterion is checked at every 1 ms step, MuJoCo's warning counters included:
// the engine's silent reset after a divergence ends the run as a failure.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <mujoco/mujoco.h>

#include "cmpc/zmp_region_plan.hpp"
#include "cmpc_physics/physics_config.hpp"
#include "cmpc_physics/robot_model.hpp"
#include "cmpc_sim/surface_motion.hpp"

namespace cmpc::physics {

enum class FailureKind { None, Tipped, Slipped, HeightDrop, BodyContact, Diverged };
const char* to_string(FailureKind k);

struct PhysicalFailure {
  FailureKind kind = FailureKind::None;
  double time = 0.0;   // s
  std::string detail;  // which foot or body, the value, the MuJoCo warning
  bool failed() const { return kind != FailureKind::None; }
};

// One 1 ms step, all in the deck frame (x, y from the deck's origin, z from its top) unless said.
struct PhysicsSample {
  double t = 0.0;
  double zmp_cmd[2] = {0, 0};   // the setpoint the firmware sent, held
  double zmp_real[2] = {0, 0};  // what the stabiliser asked of the soles (the setpoint, or clamped to them)
  double cop[2] = {0, 0};       // measured from the contact forces (NaN without contact)
  double fz = 0.0;              // N, normal force on the soles
  double com[3] = {0, 0, 0}, com_vel[3] = {0, 0, 0};  // whole robot
  double lip_zmp[2] = {0, 0};   // x_c - (xdd_c + a) / omega^2 from the COM's own motion (the LIP's ZMP)
  double deck_acc[2] = {0, 0};  // the deck's acceleration (accelerometer 0, noise-free)
  double deck_acc_ref[2] = {0, 0};
  double deck_pos[2] = {0, 0};  // world
  double foot[2][3] = {{0, 0, 0}, {0, 0, 0}};  // ankle points
  double tilt[2] = {0, 0};      // rad, sole from the deck plane
  double slip[2] = {0, 0};      // m, stance foot from where it landed
  double torso[3] = {0, 0, 0};
  double torso_tilt = 0.0;      // rad
  double share[2] = {0, 0};     // the feet's shares of the ground force (0: swing)
  int phase = 0;                // core's StancePhase (monopod: 1, single stance)
  int contacts = 0;
  bool clamped = false;         // a foot's COP had to be clamped to its sole
};

struct PlantStats {
  std::int64_t steps = 0;
  std::int64_t clamped_steps = 0;
  std::uint64_t warnings = 0;
  double max_cop_error = 0.0;     // m, |COP - realisable ZMP|, steps with every stance foot loaded
  double sum_sq_cop_error = 0.0;
  std::int64_t cop_samples = 0;
  double max_lip_gap = 0.0;       // m, |LIP-implied ZMP - COP|
  double sum_sq_lip_gap = 0.0;
  std::int64_t lip_samples = 0;
  double max_tilt = 0.0, max_slip = 0.0, min_com_z = 1e9;
  double max_swing_error = 0.0;   // m, swing ankle from its path
  double max_touchdown_speed = 0.0;  // m/s, a foot's speed on the deck when it lands
};

class LeggedPlant {
 public:
  // Throws std::runtime_error when MuJoCo refuses the model.
  LeggedPlant(const PhysicsConfig& c, bool record);
  ~LeggedPlant();
  LeggedPlant(const LeggedPlant&) = delete;
  LeggedPlant& operator=(const LeggedPlant&) = delete;

  // What the node publishes at the current time, deck frame.
  double com(int axis) const { return com_[axis]; }
  double com_vel(int axis) const { return com_vel_[axis]; }
  double com_height() const { return com_[2]; }
  // Accelerometer j on the deck (MuJoCo sensor, m/s^2) from the last step: x or y.
  double accel_reading(int sensor, int axis) const;
  double surface_acc(int axis, double t) const { return motion_[axis].acceleration(t); }

  // Advances `steps` physics steps with the ZMP setpoint (x, y; deck frame) held. Does nothing once
  // stopped().
  void advance(double zmp_x, double zmp_y, int steps);

  double time() const { return static_cast<double>(n_) * dt_; }
  const PhysicalFailure& failure() const { return failure_; }
  // The engine diverged, or fall_tail has passed since the failure: nothing more is simulated.
  bool stopped() const { return stopped_; }
  const std::vector<PhysicsSample>& samples() const { return samples_; }
  const PlantStats& stats() const { return stats_; }
  const RobotGeometry& geometry() const { return geo_; }
  // FNV-1a over the bits of qpos and qvel after every step (determinism checks).
  std::uint64_t state_hash() const { return hash_; }

 private:
  struct Leg;
  struct Ids;
  void step_once();
  void refresh_state();
  void read_com();
  void close_lip_sample();
  void hash_state();
  void drive_deck(double t);
  void plan_legs(double t);
  void touch_down(Leg& leg);
  void lift_off(Leg& leg, int step);
  void lever_shares(double t, bool initial);
  void swing_control(Leg& leg, double t);
  struct UpperBody;
  void stance_control(double t);
  Eigen::Vector3d sole_cops(const Eigen::Vector3d& deck);
  UpperBody upper_body(const Eigen::Vector3d& P, const Eigen::Vector3d& g_eff) const;
  Eigen::Vector3d torso_attitude_rate() const;
  void leg_torques(const Leg& leg, const Eigen::Vector3d& G, const Eigen::Vector3d& g_eff);
  void measure(PhysicsSample& s);
  void check_failure(const PhysicsSample& s);
  void fail(FailureKind k, const std::string& detail);
  int deck_partner(const mjContact& con) const;  // the other geom of a contact with the deck, or -1
  bool is_sole(int geom) const;
  bool sole_touches(int sole) const;  // in contact with the deck (the current step's collisions)

  PhysicsConfig cfg_;
  RobotGeometry geo_;
  mjModel* m_ = nullptr;
  mjData* d_ = nullptr;
  Ids* ids_ = nullptr;
  std::vector<Leg> legs_;
  ZmpRegionPlan<double> plan_;
  sim::SurfaceMotion motion_[2];
  double dt_ = 0.001, omega_ = 1.0;
  std::int64_t n_ = 0;
  double zmp_[2] = {0, 0};
  double deck_ref_pos_[2] = {0, 0}, deck_ref_vel_[2] = {0, 0};
  double com_[3] = {0, 0, 0}, com_vel_[3] = {0, 0, 0};
  double prev_com_vel_[2] = {0, 0};
  bool record_ = false, stopped_ = false;
  PhysicalFailure failure_;
  std::vector<PhysicsSample> samples_;
  PhysicsSample last_{};
  bool have_last_ = false;
  PlantStats stats_{};
  std::uint64_t hash_ = 1469598103934665603ull;
  int warning_seen_[mjNWARNING] = {};
};

}  // namespace cmpc::physics
