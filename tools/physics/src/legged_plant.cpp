#include "cmpc_physics/legged_plant.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <mutex>
#include <stdexcept>

#include "cmpc_physics/mj_compat.hpp"

namespace cmpc::physics {

namespace {

using V3 = Eigen::Vector3d;
constexpr double kPi = 3.14159265358979323846;
constexpr int kLegJoints = 5;  // hip roll, hip pitch, knee, ankle pitch, ankle roll
constexpr const char* kJointNames[kLegJoints] = {"hip_roll", "hip_pitch", "knee", "ankle_pitch", "ankle_roll"};
// Share of the swing foot's planned acceleration each swing-leg body takes (thigh, shank, foot):
// their COMs sit at about these fractions of the way from the hip to the ankle.
constexpr double kSwingFraction[3] = {0.2, 0.8, 1.0};
// The first swing foot's share of the ground force falls to 0 over this last part of T_init.
constexpr double kLiftRamp = 0.05;  // s

V3 vec(const mjtNum* p) { return V3(p[0], p[1], p[2]); }

// u1 a1 + u2 a2 closest to tau (least squares): two hinge axes realise a torque up to its part
// along a1 x a2, which the joints' constraints carry.
void decompose(const V3& tau, const V3& a1, const V3& a2, double& u1, double& u2) {
  const double g11 = a1.dot(a1), g12 = a1.dot(a2), g22 = a2.dot(a2);
  const double b1 = a1.dot(tau), b2 = a2.dot(tau);
  const double det = g11 * g22 - g12 * g12;
  u1 = (g22 * b1 - g12 * b2) / det;
  u2 = (g11 * b2 - g12 * b1) / det;
}

// The swing's horizontal motion ends at this fraction of T_ss; the sole then only descends, so that
// it meets the deck with no horizontal speed whatever its last millimetres' tracking error.
constexpr double kHorizontalEnd = 0.8;

// Minimum-jerk progress s(u), u in [0, 1], with its first and second derivative in u.
void min_jerk(double u, double& s, double& ds, double& dds) {
  s = u * u * u * (10.0 - 15.0 * u + 6.0 * u * u);
  ds = 30.0 * u * u * (1.0 - u) * (1.0 - u);
  dds = 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u);
}

// Apex profile b(u) = N u^3 (1 - u)^4, N = 7^7 / (3^3 4^4) so that its peak (at u = 3/7) is 1: zero
// value, speed and acceleration at lift-off and touchdown, and a slow final descent (speed ~ (1 - u)^3).
void apex(double u, double& b, double& db, double& ddb) {
  constexpr double N = 823543.0 / 6912.0;
  const double v = 1.0 - u;
  b = N * u * u * u * v * v * v * v;
  db = N * u * u * v * v * v * (3.0 - 7.0 * u);
  ddb = 6.0 * N * u * v * v * (1.0 - 6.0 * u + 7.0 * u * u);
}

const char* warning_name(int w) {
  switch (w) {
    case mjWARN_INERTIA: return "INERTIA";
    case mjWARN_CONTACTFULL: return "CONTACTFULL";
    case mjWARN_CNSTRFULL: return "CNSTRFULL";
    case mjWARN_VGEOMFULL: return "VGEOMFULL";
    case mjWARN_BADQPOS: return "BADQPOS";
    case mjWARN_BADQVEL: return "BADQVEL";
    case mjWARN_BADQACC: return "BADQACC";
    case mjWARN_BADCTRL: return "BADCTRL";
    default: return "other";
  }
}

}  // namespace

const char* to_string(FailureKind k) {
  switch (k) {
    case FailureKind::None: return "none";
    case FailureKind::Tipped: return "tipped";
    case FailureKind::Slipped: return "slipped";
    case FailureKind::HeightDrop: return "height_drop";
    case FailureKind::BodyContact: return "body_contact";
    case FailureKind::Diverged: return "diverged";
  }
  return "?";
}

struct LeggedPlant::Ids {
  int torso = -1, deck = -1, deck_geom = -1;
  int deck_q[2] = {-1, -1}, deck_v[2] = {-1, -1}, deck_motor[2] = {-1, -1};
  int sensor_adr[4] = {-1, -1, -1, -1};
};

struct LeggedPlant::Leg {
  int joint[kLegJoints] = {}, dof[kLegJoints] = {}, qadr[kLegJoints] = {}, motor[kLegJoints] = {};
  int thigh = -1, shank = -1, foot = -1, sole = -1;
  bool stance = true;
  double share = 0.0;
  double land[2] = {0, 0};      // deck frame, where the foot landed (slip reference)
  double lift[3] = {0, 0, 0};   // deck frame, ankle where the swing began
  double target[2] = {0, 0};    // deck frame, the foothold
  double swing_t0 = 0.0, swing_T = 0.1;
  int swing_step = 0;           // the plan's step this leg last lifted off for
  V3 plan_acc = V3::Zero();     // deck frame, planned ankle acceleration (swing)
  V3 cop = V3::Zero();          // world, the COP asked of this sole
};

LeggedPlant::LeggedPlant(const PhysicsConfig& c, bool record)
    : cfg_(c),
      geo_(robot_geometry(c)),
      motion_{sim::SurfaceMotion(c.host.sim.scenario, Axis::X, c.host.sim.run_duration() + c.host.sim.T_c + 10.0),
              sim::SurfaceMotion(c.host.sim.scenario, Axis::Y, c.host.sim.run_duration() + c.host.sim.T_c + 10.0)},
      dt_(c.phys.dt),
      omega_(std::sqrt(c.host.sim.g / c.host.sim.l)),
      record_(record) {
  static std::once_flag quiet;
  std::call_once(quiet, quiet_mujoco_warnings);
  if (plan_.configure(c.host.sim.gait) != Status::Ok) throw std::runtime_error("physics: the gait is invalid");
  m_ = load_model_from_string(robot_mjcf(c, geo_));
  m_->opt.gravity[2] = -c.host.sim.g;
  d_ = mj_makeData(m_);
  ids_ = new Ids();
  Ids& I = *ids_;
  I.torso = mj_name2id(m_, mjOBJ_BODY, "torso");
  I.deck = mj_name2id(m_, mjOBJ_BODY, "deck");
  I.deck_geom = mj_name2id(m_, mjOBJ_GEOM, "deck");
  const char* deck_names[2] = {"deck_x", "deck_y"};
  for (int a = 0; a < 2; ++a) {
    const int j = mj_name2id(m_, mjOBJ_JOINT, deck_names[a]);
    I.deck_q[a] = m_->jnt_qposadr[j];
    I.deck_v[a] = m_->jnt_dofadr[j];
    I.deck_motor[a] = mj_name2id(m_, mjOBJ_ACTUATOR, deck_names[a]);
  }
  for (int j = 0; j < c.host.plant.accel_count; ++j)
    I.sensor_adr[j] = m_->sensor_adr[mj_name2id(m_, mjOBJ_SENSOR, ("accel" + std::to_string(j)).c_str())];
  legs_.resize(static_cast<std::size_t>(geo_.legs));
  for (int i = 0; i < geo_.legs; ++i) {
    Leg& L = legs_[static_cast<std::size_t>(i)];
    const std::string s = std::to_string(i);
    for (int k = 0; k < kLegJoints; ++k) {
      const std::string n = kJointNames[k] + s;
      L.joint[k] = mj_name2id(m_, mjOBJ_JOINT, n.c_str());
      L.dof[k] = m_->jnt_dofadr[L.joint[k]];
      L.qadr[k] = m_->jnt_qposadr[L.joint[k]];
      L.motor[k] = mj_name2id(m_, mjOBJ_ACTUATOR, n.c_str());
    }
    L.thigh = mj_name2id(m_, mjOBJ_BODY, ("thigh" + s).c_str());
    L.shank = mj_name2id(m_, mjOBJ_BODY, ("shank" + s).c_str());
    L.foot = mj_name2id(m_, mjOBJ_BODY, ("foot" + s).c_str());
    L.sole = mj_name2id(m_, mjOBJ_GEOM, ("sole" + s).c_str());
    L.share = 1.0 / geo_.legs;
  }
  mj_resetData(m_, d_);
  mj_forward(m_, d_);  // kinematics and sensors of the initial state (mj_resetData leaves them zero)
  for (Leg& L : legs_) {
    L.land[0] = d_->xpos[3 * L.foot];
    L.land[1] = d_->xpos[3 * L.foot + 1];
  }
  for (int w = 0; w < mjNWARNING; ++w) warning_seen_[w] = d_->warning[w].number;
  refresh_state();
  if (record_) samples_.reserve(static_cast<std::size_t>(std::llround(c.host.sim.run_duration() / dt_)) + 16);
}

LeggedPlant::~LeggedPlant() {
  delete ids_;
  if (d_) mj_deleteData(d_);
  if (m_) mj_deleteModel(m_);
}

double LeggedPlant::accel_reading(int sensor, int axis) const {
  const int adr = ids_->sensor_adr[sensor & 3];
  return adr < 0 ? 0.0 : d_->sensordata[adr + (axis & 1)];
}

// The whole robot's COM and its velocity in the deck frame, from the current kinematics.
void LeggedPlant::read_com() {
  mj_subtreeVel(m_, d_);
  const Ids& I = *ids_;
  for (int a = 0; a < 3; ++a) {
    const double deck_p = a < 2 ? d_->qpos[I.deck_q[a]] : 0.0;
    const double deck_v = a < 2 ? d_->qvel[I.deck_v[a]] : 0.0;
    com_[a] = d_->subtree_com[3 * I.torso + a] - deck_p;
    com_vel_[a] = d_->subtree_linvel[3 * I.torso + a] - deck_v;
  }
}

// The same for the current qpos/qvel after a step (fresh kinematics: after mj_step2 they would
// belong to the state before the step).
void LeggedPlant::refresh_state() {
  mj_kinematics(m_, d_);
  mj_comPos(m_, d_);
  mj_comVel(m_, d_);
  read_com();
}

void LeggedPlant::advance(double zmp_x, double zmp_y, int steps) {
  zmp_[0] = zmp_x;
  zmp_[1] = zmp_y;
  for (int i = 0; i < steps && !stopped_; ++i) step_once();
  if (!stopped_) refresh_state();
}

// Computed-force deck: F = M a_ref + PD on the reference the acceleration integrates to
// (omega_n = 2 pi 20 Hz); M includes the robot, so its reactions barely move the deck's acceleration.
void LeggedPlant::drive_deck(double t) {
  const Ids& I = *ids_;
  const double M = m_->body_mass[I.deck] + geo_.total_mass();
  const double wn = 2.0 * kPi * 20.0;
  for (int a = 0; a < 2; ++a) {
    const double acc = motion_[a].acceleration(t);
    const double x = d_->qpos[I.deck_q[a]], v = d_->qvel[I.deck_v[a]];
    d_->ctrl[I.deck_motor[a]] = M * acc + M * wn * wn * (deck_ref_pos_[a] - x) + 2.0 * M * wn * (deck_ref_vel_[a] - v);
    // The reference for the next step (semi-implicit Euler, as MuJoCo integrates the deck).
    deck_ref_vel_[a] += acc * dt_;
    deck_ref_pos_[a] += deck_ref_vel_[a] * dt_;
  }
}

// Stance and swing from the gait plan (the firmware's own plan: the gait config), and the shares of
// the ground force. Monopod: its one foot is always the stance foot.
void LeggedPlant::touch_down(Leg& L) {
  if (!L.stance) {  // the slip reference, and how fast the foot still moved
    L.land[0] = d_->xpos[3 * L.foot] - d_->qpos[ids_->deck_q[0]];
    L.land[1] = d_->xpos[3 * L.foot + 1] - d_->qpos[ids_->deck_q[1]];
    double v6[6];
    mj_objectVelocity(m_, d_, mjOBJ_BODY, L.foot, v6, 0);
    const double vx = v6[3] - d_->qvel[ids_->deck_v[0]], vy = v6[4] - d_->qvel[ids_->deck_v[1]];
    stats_.max_touchdown_speed = std::fmax(stats_.max_touchdown_speed, std::sqrt(vx * vx + vy * vy + v6[5] * v6[5]));
  }
  L.stance = true;
}

// The path from here to the plan's foothold of `step`.
void LeggedPlant::lift_off(Leg& W, int step) {
  const GaitParams<double>& g = plan_.gait();
  W.swing_step = step;
  W.stance = false;
  W.lift[0] = d_->xpos[3 * W.foot] - d_->qpos[ids_->deck_q[0]];
  W.lift[1] = d_->xpos[3 * W.foot + 1] - d_->qpos[ids_->deck_q[1]];
  W.lift[2] = d_->xpos[3 * W.foot + 2];
  W.target[0] = plan_.landing(step, Axis::X);
  W.target[1] = plan_.landing(step, Axis::Y);
  W.swing_t0 = g.T_init + (step - 1) * plan_.step_period();
  W.swing_T = g.T_ss;
}

// Initial and final double stance: the share of foot 1 by the lever rule, from the ZMP's
// projection on the segment between the feet; the first swing foot unloads before it lifts.
void LeggedPlant::lever_shares(double t, bool initial) {
  const GaitParams<double>& g = plan_.gait();
  const V3 f0 = vec(d_->xpos + 3 * legs_[0].foot), f1 = vec(d_->xpos + 3 * legs_[1].foot);
  const V3 p(zmp_[0] + d_->qpos[ids_->deck_q[0]], zmp_[1] + d_->qpos[ids_->deck_q[1]], 0.0);
  V3 seg = f1 - f0, rel = p - f0;
  seg.z() = 0.0;
  rel.z() = 0.0;
  double s1 = std::clamp(rel.dot(seg) / std::max(seg.squaredNorm(), 1e-9), 0.0, 1.0);
  if (initial) {
    const bool sw_is_1 = g.first == Foot::Left;
    const double cap = std::clamp((g.T_init - t) / kLiftRamp, 0.0, 1.0);
    const double s_sw = std::min(sw_is_1 ? s1 : 1.0 - s1, cap);
    s1 = sw_is_1 ? s_sw : 1.0 - s_sw;
  }
  legs_[0].share = 1.0 - s1;
  legs_[1].share = s1;
}

// Stance and swing from the gait plan (the firmware's own plan: the gait config), and the shares of
// the ground force. Monopod: its one foot is always the stance foot.
void LeggedPlant::plan_legs(double t) {
  if (geo_.legs == 1) {
    legs_[0].stance = true;
    legs_[0].share = 1.0;
    return;
  }
  const GaitParams<double>& g = plan_.gait();
  const GaitPhase<double> ph = plan_.phase(t);
  if (ph.phase == StancePhase::InitialDouble || ph.phase == StancePhase::Final) {
    for (Leg& L : legs_) touch_down(L);
    lever_shares(t, ph.phase == StancePhase::InitialDouble);
    return;
  }
  const Foot swing = (ph.step % 2) != 0 ? g.first : (g.first == Foot::Right ? Foot::Left : Foot::Right);
  Leg& W = legs_[swing == Foot::Right ? 0 : 1];
  Leg& S = legs_[swing == Foot::Right ? 1 : 0];
  if (ph.phase == StancePhase::Double) {
    touch_down(W);
    touch_down(S);
    // The plan's region moves from the old stance foot to the new one over T_ds: so do the shares.
    W.share = ph.fraction;
    S.share = 1.0 - ph.fraction;
    return;
  }
  touch_down(S);
  S.share = 1.0;
  W.share = 0.0;
  if (W.swing_step != ph.step) {
    lift_off(W, ph.step);
    return;
  }
  // Early touchdown: a sole that meets the deck in its final descent stands from then on (with no
  // share of the load until the double stance); pushing its path on into the deck would only load
  // it through the swing leg's PD.
  if (!W.stance && (t - W.swing_t0) > kHorizontalEnd * W.swing_T && sole_touches(W.sole)) touch_down(W);
}

// Swing leg: joint PD to the closed-form inverse kinematics of the path, with MuJoCo's bias forces
// (gravity, Coriolis) as feed-forward. Leg vector in the torso frame, hip roll r then pitch p:
// d = L (-sin p, cos p sin r, -cos p cos r); the ankle undoes both so that the sole stays level.
void LeggedPlant::swing_control(Leg& L, double t) {
  const double T = L.swing_T, Th = kHorizontalEnd * T;
  const double u = std::clamp((t - L.swing_t0) / T, 0.0, 1.0);
  double s, ds, dds, b, db, ddb;
  min_jerk(std::min(u / kHorizontalEnd, 1.0), s, ds, dds);
  apex(u, b, db, ddb);
  const double deck[2] = {d_->qpos[ids_->deck_q[0]], d_->qpos[ids_->deck_q[1]]};
  const double deck_v[2] = {d_->qvel[ids_->deck_v[0]], d_->qvel[ids_->deck_v[1]]};
  V3 target, vel;
  for (int a = 0; a < 2; ++a) {
    const double span = L.target[a] - L.lift[a];
    target[a] = deck[a] + L.lift[a] + span * s;
    vel[a] = deck_v[a] + span * ds / Th;
    L.plan_acc[a] = span * dds / (Th * Th);
  }
  const double rest = geo_.ankle_height;
  target.z() = rest + (L.lift[2] - rest) * (1.0 - s) + cfg_.phys.swing_height * b;
  vel.z() = -(L.lift[2] - rest) * ds / Th + cfg_.phys.swing_height * db / T;
  L.plan_acc.z() = -(L.lift[2] - rest) * dds / (Th * Th) + cfg_.phys.swing_height * ddb / (T * T);
  const V3 ankle = vec(d_->xpos + 3 * L.foot);
  stats_.max_swing_error = std::fmax(stats_.max_swing_error, (ankle - target).norm());

  const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R(d_->xmat + 9 * ids_->torso);
  const V3 hip = vec(d_->xanchor + 3 * L.joint[0]);
  double v6[6];
  mj_objectVelocity(m_, d_, mjOBJ_BODY, ids_->torso, v6, 0);
  const V3 w(v6[0], v6[1], v6[2]), v_torso(v6[3], v6[4], v6[5]);
  const V3 hip_vel = v_torso + w.cross(hip - vec(d_->xipos + 3 * ids_->torso));
  auto ik = [&](const V3& leg_world, double q[kLegJoints]) {
    const V3 dl = R.transpose() * leg_world;
    const double len = dl.norm();
    const double pitch = std::asin(std::clamp(-dl.x() / len, -1.0, 1.0));
    const double roll = std::atan2(dl.y(), -dl.z());
    q[0] = roll;
    q[1] = pitch;
    q[2] = len - geo_.leg_rest;
    q[3] = -pitch;
    q[4] = -roll;
  };
  // Joint references and their rates by central differences of the IK along the path (to second
  // order: the planned acceleration) and along the hip's own motion.
  const double h = 1e-3;  // s
  V3 acc = L.plan_acc;
  for (int a = 0; a < 2; ++a) acc[a] += motion_[a].acceleration(t);
  double q_ref[kLegJoints], q_next[kLegJoints], q_prev[kLegJoints];
  ik(target - hip, q_ref);
  ik(target + h * vel + 0.5 * h * h * acc - (hip + h * hip_vel), q_next);
  ik(target - h * vel + 0.5 * h * h * acc - (hip - h * hip_vel), q_prev);
  const double wn = 2.0 * kPi * cfg_.phys.swing_hz;
  for (int k = 0; k < kLegJoints; ++k) {
    const int dof = L.dof[k];
    const double Mjj = d_->qM[m_->dof_Madr[dof]];  // diagonal of the joint-space inertia
    const double q = d_->qpos[L.qadr[k]], qd = d_->qvel[dof];
    const double qd_ref = (q_next[k] - q_prev[k]) / (2.0 * h);
    const double qdd_ref = (q_next[k] - 2.0 * q_ref[k] + q_prev[k]) / (h * h);
    d_->ctrl[L.motor[k]] =
        d_->qfrc_bias[dof] + Mjj * (qdd_ref + wn * wn * (q_ref[k] - q) + 2.0 * wn * (qd_ref - qd));
  }
}

// Each stance foot's COP: the plan-shared point plus the ZMP's offset from it, clamped to the sole.
// Returns the ZMP the soles can realise (world), the shares' mean of the feet's COPs.
V3 LeggedPlant::sole_cops(const V3& deck) {
  const V3 p_cmd(zmp_[0] + deck.x(), zmp_[1] + deck.y(), 0.0);
  V3 centre = V3::Zero();
  for (const Leg& L : legs_)
    if (L.stance) centre += L.share * V3(d_->xpos[3 * L.foot], d_->xpos[3 * L.foot + 1], 0.0);
  const V3 offset = p_cmd - centre;
  V3 P = V3::Zero();
  bool clamped = false;
  const double hx = geo_.foot_half[0] * cfg_.phys.sole_use, hy = geo_.foot_half[1] * cfg_.phys.sole_use;
  for (Leg& L : legs_) {
    if (!L.stance) continue;
    const V3 fc(d_->xpos[3 * L.foot], d_->xpos[3 * L.foot + 1], 0.0);
    const V3 c = fc + offset;
    const double cx = std::clamp(c.x(), fc.x() - hx, fc.x() + hx), cy = std::clamp(c.y(), fc.y() - hy, fc.y() + hy);
    clamped = clamped || cx != c.x() || cy != c.y();
    L.cop = V3(cx, cy, 0.0);
    P += L.share * L.cop;
  }
  last_.clamped = clamped;
  last_.zmp_real[0] = P.x() - deck.x();
  last_.zmp_real[1] = P.y() - deck.y();
  return P;
}

// The upper body: everything but the stance feet. Its mass and COM, the swing leg's planned
// inertial forces (relative to the torso's) with their moment about P, the stance feet's weights
// and their moment about P.
struct LeggedPlant::UpperBody {
  double mass = 0.0;
  V3 com = V3::Zero(), swing_force = V3::Zero(), swing_moment = V3::Zero();
  V3 foot_weight = V3::Zero(), foot_moment = V3::Zero();
};

LeggedPlant::UpperBody LeggedPlant::upper_body(const V3& P, const V3& g_eff) const {
  UpperBody u;
  for (int b = 1; b < m_->nbody; ++b) {
    if (b == ids_->deck) continue;
    bool stance_foot = false;
    for (const Leg& L : legs_) stance_foot = stance_foot || (L.stance && b == L.foot);
    const double mb = m_->body_mass[b];
    const V3 x = vec(d_->xipos + 3 * b);
    if (stance_foot) {
      u.foot_moment += (x - P).cross(mb * g_eff);
      u.foot_weight += mb * g_eff;
      continue;
    }
    u.mass += mb;
    u.com += mb * x;
    for (const Leg& L : legs_) {
      if (L.stance) continue;
      const int part = b == L.thigh ? 0 : b == L.shank ? 1 : b == L.foot ? 2 : -1;
      if (part < 0) continue;
      const V3 f = mb * kSwingFraction[part] * L.plan_acc;
      u.swing_force += f;
      u.swing_moment += (x - P).cross(f);
    }
  }
  u.com /= u.mass;
  return u;
}

// The torso attitude loop: the angular momentum rate that levels it (roll and pitch; its yaw is
// the legs').
V3 LeggedPlant::torso_attitude_rate() const {
  const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R(d_->xmat + 9 * ids_->torso);
  double v6[6];
  mj_objectVelocity(m_, d_, mjOBJ_BODY, ids_->torso, v6, 0);
  const V3 up_err(R(1, 2), -R(0, 2), 0.0);  // z_torso x z_world
  const double wt = 2.0 * kPi * cfg_.phys.torso_hz;
  const double* inertia = m_->body_inertia + 3 * ids_->torso;
  return V3(inertia[0] * (wt * wt * up_err.x() - 2.0 * wt * v6[0]), inertia[1] * (wt * wt * up_err.y() - 2.0 * wt * v6[1]),
            0.0);
}

// One stance leg carrying its share of the ground force G: the foot's moment balance about its COP
// gives the ankle torque, the massless leg's balance the hip torque, the knee pushes along the leg.
void LeggedPlant::leg_torques(const Leg& L, const V3& G, const V3& g_eff) {
  const double mf = m_->body_mass[L.foot];
  const V3 Fi = L.share * G + mf * g_eff;  // through the ankle
  const V3 xf = vec(d_->xipos + 3 * L.foot), xa = vec(d_->xanchor + 3 * L.joint[3]);
  const V3 xh = vec(d_->xanchor + 3 * L.joint[0]);
  const V3 tau_a = (xf - L.cop).cross(mf * g_eff) - (xa - L.cop).cross(Fi);  // foot on shank
  const V3 tau_h = tau_a + (xa - xh).cross(Fi);                             // leg on torso
  double u1, u2;
  decompose(-tau_a, vec(d_->xaxis + 3 * L.joint[3]), vec(d_->xaxis + 3 * L.joint[4]), u1, u2);
  d_->ctrl[L.motor[3]] = u1;
  d_->ctrl[L.motor[4]] = u2;
  decompose(-tau_h, vec(d_->xaxis + 3 * L.joint[0]), vec(d_->xaxis + 3 * L.joint[1]), u1, u2);
  d_->ctrl[L.motor[0]] = u1;
  d_->ctrl[L.motor[1]] = u2;
  d_->ctrl[L.motor[2]] = -Fi.dot(vec(d_->xaxis + 3 * L.joint[2]));  // the knee pushes the hip away
}

// The stance legs: see the header. All vectors in world coordinates; accelerations relative to the
// deck, with the deck's acceleration in the effective gravity g_eff = (-a_x, -a_y, -g).
void LeggedPlant::stance_control(double t) {
  const double g = cfg_.host.sim.g;
  const V3 deck(d_->qpos[ids_->deck_q[0]], d_->qpos[ids_->deck_q[1]], 0.0);
  const V3 g_eff(-motion_[0].acceleration(t), -motion_[1].acceleration(t), -g);
  const V3 P = sole_cops(deck);
  const UpperBody u = upper_body(P, g_eff);
  // COM height: its vertical acceleration, then the upper body's vertical force.
  const double wh = 2.0 * kPi * cfg_.phys.height_hz;
  const double zdd = wh * wh * (cfg_.host.sim.l - com_[2]) - 2.0 * wh * com_vel_[2];
  V3 Q;
  Q.z() = u.mass * g + geo_.total_mass() * zdd - u.swing_force.z();
  // Moment balance about P: (c_u - P) x Q = R_m, horizontal components.
  const V3 r = u.com - P;
  const V3 Rm = u.foot_moment - torso_attitude_rate() - u.swing_moment;
  Q.x() = (Rm.y() + r.x() * Q.z()) / r.z();
  Q.y() = (r.y() * Q.z() - Rm.x()) / r.z();
  const V3 F = Q + u.swing_force;  // what the stance legs carry into the upper body
  const V3 G = F - u.foot_weight;  // the ground's force on the robot
  for (const Leg& L : legs_)
    if (L.stance) leg_torques(L, G, g_eff);
}

void LeggedPlant::step_once() {
  const double t = time();
  const Ids& I = *ids_;
  // A push on the torso (tests): an external force through its COM.
  const bool pushing = t >= cfg_.phys.push_start && t < cfg_.phys.push_start + cfg_.phys.push_duration;
  d_->xfrc_applied[6 * I.torso] = pushing ? cfg_.phys.push_x : 0.0;
  d_->xfrc_applied[6 * I.torso + 1] = pushing ? cfg_.phys.push_y : 0.0;

  mj_step1(m_, d_);  // kinematics, collisions and velocities of the current state
  read_com();
  if (have_last_) close_lip_sample();
  prev_com_vel_[0] = com_vel_[0];
  prev_com_vel_[1] = com_vel_[1];

  drive_deck(t);
  plan_legs(t);
  for (Leg& L : legs_)
    if (!L.stance) swing_control(L, t);
  stance_control(t);

  PhysicsSample s = last_;
  s.t = t;
  s.lip_zmp[0] = s.lip_zmp[1] = std::numeric_limits<double>::quiet_NaN();  // known one step later
  s.zmp_cmd[0] = zmp_[0];
  s.zmp_cmd[1] = zmp_[1];
  s.deck_pos[0] = d_->qpos[I.deck_q[0]];
  s.deck_pos[1] = d_->qpos[I.deck_q[1]];
  for (int a = 0; a < 3; ++a) {
    s.com[a] = com_[a];
    s.com_vel[a] = com_vel_[a];
  }
  for (int a = 0; a < 2; ++a) s.deck_acc_ref[a] = motion_[a].acceleration(t);
  s.phase = geo_.legs == 1 ? static_cast<int>(StancePhase::Single) : static_cast<int>(plan_.phase(t).phase);

  mj_step2(m_, d_);  // actuation, constraint solver, integration
  ++n_;
  measure(s);
  check_failure(s);
  last_ = s;
  have_last_ = true;
  if (record_) samples_.push_back(s);
  hash_state();
}

// The LIP-implied ZMP of the previous step, now that its velocity change is known.
void LeggedPlant::close_lip_sample() {
  for (int a = 0; a < 2; ++a) {
    const double cdd = (com_vel_[a] - prev_com_vel_[a]) / dt_;
    last_.lip_zmp[a] = last_.com[a] - (cdd + last_.deck_acc_ref[a]) / (omega_ * omega_);
  }
  const bool loaded = last_.fz > 0.5 * geo_.total_mass() * cfg_.host.sim.g && !failure_.failed();
  if (loaded && last_.t > 0.05) {
    const double e = std::hypot(last_.lip_zmp[0] - last_.cop[0], last_.lip_zmp[1] - last_.cop[1]);
    stats_.max_lip_gap = std::fmax(stats_.max_lip_gap, e);
    stats_.sum_sq_lip_gap += e * e;
    ++stats_.lip_samples;
  }
  if (record_) {
    samples_.back().lip_zmp[0] = last_.lip_zmp[0];
    samples_.back().lip_zmp[1] = last_.lip_zmp[1];
  }
}

// FNV-1a over the bits of qpos and qvel.
void LeggedPlant::hash_state() {
  auto mix = [&](const mjtNum* v, int n) {
    for (int i = 0; i < n; ++i) {
      std::uint64_t bits;
      std::memcpy(&bits, &v[i], sizeof bits);
      hash_ = (hash_ ^ bits) * 1099511628211ull;
    }
  };
  mix(d_->qpos, m_->nq);
  mix(d_->qvel, m_->nv);
}

int LeggedPlant::deck_partner(const mjContact& con) const {
  const int deck = ids_->deck_geom;
  return con.geom1 == deck ? con.geom2 : con.geom2 == deck ? con.geom1 : -1;
}

bool LeggedPlant::sole_touches(int sole) const {
  for (int i = 0; i < d_->ncon; ++i)
    if (deck_partner(d_->contact[i]) == sole && d_->contact[i].dist <= 0.0) return true;
  return false;
}

bool LeggedPlant::is_sole(int geom) const {
  for (const Leg& L : legs_)
    if (geom == L.sole) return true;
  return false;
}

// The COP from the sole-deck contacts of the step just solved (their positions belong to the state
// before the step, as the deck position in s does), feet, tilt, slip.
void LeggedPlant::measure(PhysicsSample& s) {
  const Ids& I = *ids_;
  double fz = 0.0, mx = 0.0, my = 0.0;
  int contacts = 0;
  for (int i = 0; i < d_->ncon; ++i) {
    const mjContact& con = d_->contact[i];
    const int other = deck_partner(con);
    if (other < 0 || !is_sole(other)) continue;
    double f6[6], fw[3];
    mj_contactForce(m_, d_, i, f6);
    mju_mulMatTVec(fw, con.frame, f6, 3, 3);  // contact frame -> world: the force on geom2
    if (con.geom1 == other)
      for (double& v : fw) v = -v;  // the force on the sole
    fz += fw[2];
    mx += con.pos[0] * fw[2] - con.pos[2] * fw[0];  // moments about the deck's top plane z = 0
    my += con.pos[1] * fw[2] - con.pos[2] * fw[1];
    ++contacts;
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  s.fz = fz;
  s.contacts = contacts;
  s.cop[0] = fz > 1e-9 ? mx / fz - s.deck_pos[0] : nan;
  s.cop[1] = fz > 1e-9 ? my / fz - s.deck_pos[1] : nan;
  s.deck_acc[0] = accel_reading(0, 0);
  s.deck_acc[1] = accel_reading(0, 1);
  for (std::size_t i = 0; i < legs_.size(); ++i) {
    const Leg& L = legs_[i];
    const double* x = d_->xpos + 3 * L.foot;
    s.foot[i][0] = x[0] - s.deck_pos[0];
    s.foot[i][1] = x[1] - s.deck_pos[1];
    s.foot[i][2] = x[2];
    s.tilt[i] = std::acos(std::clamp(d_->xmat[9 * L.foot + 8], -1.0, 1.0));
    s.slip[i] = L.stance ? std::hypot(s.foot[i][0] - L.land[0], s.foot[i][1] - L.land[1]) : 0.0;
    s.share[i] = L.stance ? L.share : 0.0;
  }
  const double* xt = d_->xpos + 3 * I.torso;
  for (int a = 0; a < 3; ++a) s.torso[a] = xt[a] - (a < 2 ? s.deck_pos[a] : 0.0);
  s.torso_tilt = std::acos(std::clamp(d_->xmat[9 * I.torso + 8], -1.0, 1.0));
}

void LeggedPlant::fail(FailureKind k, const std::string& detail) {
  if (failure_.failed()) return;
  failure_.kind = k;
  failure_.time = time() - dt_;  // the step that showed it began then
  failure_.detail = detail;
}

// The physical failure criterion (docs/formulation.md section 10), every step.
void LeggedPlant::check_failure(const PhysicsSample& s) {
  ++stats_.steps;
  if (s.clamped) ++stats_.clamped_steps;
  // The engine: any new warning (a divergence makes 2.2.2 reset mjData and go on silently).
  for (int w = 0; w < mjNWARNING; ++w) {
    if (d_->warning[w].number == warning_seen_[w]) continue;
    stats_.warnings += static_cast<std::uint64_t>(d_->warning[w].number - warning_seen_[w]);
    warning_seen_[w] = d_->warning[w].number;
    fail(FailureKind::Diverged, std::string("MuJoCo warning ") + warning_name(w));
    stopped_ = true;
  }
  bool finite = std::fabs(d_->time - time()) < 0.5 * dt_;
  for (int i = 0; i < m_->nq && finite; ++i) finite = std::isfinite(d_->qpos[i]);
  if (!finite) {
    fail(FailureKind::Diverged, "non-finite state or a reset of the engine's time");
    stopped_ = true;
  }
  if (stopped_) return;
  const double l = cfg_.host.sim.l;
  stats_.min_com_z = std::fmin(stats_.min_com_z, s.com[2]);
  if (!failure_.failed()) {
    for (std::size_t i = 0; i < legs_.size(); ++i) {
      stats_.max_tilt = std::fmax(stats_.max_tilt, s.tilt[i]);
      stats_.max_slip = std::fmax(stats_.max_slip, s.slip[i]);
    }
    bool every_stance_loaded = s.contacts > 0 && s.fz > 0.5 * geo_.total_mass() * cfg_.host.sim.g;
    if (every_stance_loaded && s.t > 0.05 && !s.clamped) {
      const double e = std::hypot(s.cop[0] - s.zmp_real[0], s.cop[1] - s.zmp_real[1]);
      stats_.max_cop_error = std::fmax(stats_.max_cop_error, e);
      stats_.sum_sq_cop_error += e * e;
      ++stats_.cop_samples;
    }
  }
  char buf[160];
  for (std::size_t i = 0; i < legs_.size(); ++i) {
    if (s.tilt[i] > cfg_.phys.tilt_limit) {
      std::snprintf(buf, sizeof buf, "foot %zu tilted %.3f rad (limit %.3f)", i, s.tilt[i], cfg_.phys.tilt_limit);
      fail(FailureKind::Tipped, buf);
    }
    if (s.slip[i] > cfg_.phys.slip_limit) {
      std::snprintf(buf, sizeof buf, "foot %zu slipped %.4f m (limit %.4f)", i, s.slip[i], cfg_.phys.slip_limit);
      fail(FailureKind::Slipped, buf);
    }
  }
  if (s.com[2] < l - cfg_.phys.drop_limit) {
    std::snprintf(buf, sizeof buf, "COM at %.4f m (limit %.4f)", s.com[2], l - cfg_.phys.drop_limit);
    fail(FailureKind::HeightDrop, buf);
  }
  for (int i = 0; i < d_->ncon; ++i) {
    const int other = deck_partner(d_->contact[i]);
    if (other < 0 || is_sole(other)) continue;
    const char* name = mj_id2name(m_, mjOBJ_BODY, m_->geom_bodyid[other]);
    fail(FailureKind::BodyContact, std::string("body ") + (name ? name : "?") + " touched the deck");
  }
  if (failure_.failed() && time() >= failure_.time + cfg_.phys.fall_tail) stopped_ = true;
}

}  // namespace cmpc::physics
