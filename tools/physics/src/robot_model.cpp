#include "cmpc_physics/robot_model.hpp"

#include <cstdio>
#include <string>

namespace cmpc::physics {

namespace {

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}

std::string vec(double a, double b, double c) { return num(a) + " " + num(b) + " " + num(c); }

std::string joint(const std::string& name, const char* type, const char* axis, const char* range) {
  return "<joint name=\"" + name + "\" type=\"" + type + "\" axis=\"" + axis + "\" limited=\"true\" range=\"" +
         range + "\"/>";
}

// One leg below the torso: thigh (hip roll, pitch) -> shank (telescoping knee along -z) -> foot
// (ankle pitch, roll). Collision classes: contype 2 / conaffinity 1 touches the deck (contype 1)
// only, never the other leg.
std::string leg(const RobotGeometry& g, int i, double y) {
  const std::string s = std::to_string(i);
  const double fh = g.foot_half[2];
  std::string x = "<body name=\"thigh" + s + "\" pos=\"" + vec(0, y, -g.hip_below) + "\">";
  x += joint("hip_roll" + s, "hinge", "1 0 0", "-40 40") + joint("hip_pitch" + s, "hinge", "0 1 0", "-60 60");
  x += "<geom type=\"capsule\" fromto=\"0 0 0 0 0 " + num(-0.4 * g.leg_rest) + "\" size=\"0.012\" mass=\"" +
       num(g.thigh_mass) + "\"/>";
  x += "<body name=\"shank" + s + "\" pos=\"" + vec(0, 0, -g.leg_rest) + "\">";
  x += joint("knee" + s, "slide", "0 0 -1", "-0.08 0.06");
  x += "<geom type=\"capsule\" fromto=\"0 0 0.02 0 0 " + num(0.4 * g.leg_rest) + "\" size=\"0.01\" mass=\"" +
       num(g.shank_mass) + "\"/>";
  x += "<body name=\"foot" + s + "\">";
  x += joint("ankle_pitch" + s, "hinge", "0 1 0", "-60 60") + joint("ankle_roll" + s, "hinge", "1 0 0", "-40 40");
  x += "<geom name=\"sole" + s + "\" type=\"box\" pos=\"" + vec(0, 0, -(g.ankle_height - fh)) + "\" size=\"" +
       vec(g.foot_half[0], g.foot_half[1], fh) + "\" mass=\"" + num(g.foot_mass) + "\"/>";
  x += "</body></body></body>";
  return x;
}

std::string motors(int legs) {
  std::string x;
  for (int i = 0; i < legs; ++i)
    for (const char* j : {"hip_roll", "hip_pitch", "knee", "ankle_pitch", "ankle_roll"}) {
      const std::string n = std::string(j) + std::to_string(i);
      x += "<motor name=\"" + n + "\" joint=\"" + n + "\"/>";
    }
  return x;
}

}  // namespace

RobotGeometry robot_geometry(const PhysicsConfig& c) {
  RobotGeometry g;
  g.legs = c.phys.model == RobotModel::Monopod ? 1 : 2;
  g.hip_y = g.legs == 1 ? 0.0 : c.host.sim.gait.s_y / 2.0;
  g.foot_half[0] = c.phys.foot_x / 2.0;
  g.foot_half[1] = c.phys.foot_y / 2.0;
  g.com_height = c.host.sim.l;
  // COM height with the torso at z_t: the leg masses sit at fixed heights relative to the sole and
  // the hip (thigh COM 0.2 L below the hip, shank COM 0.2 L above the ankle, foot at the sole's
  // centre). Linear in z_t, solved for COM = l.
  const double ankle = g.ankle_height, foot_c = g.foot_half[2];
  // hip = z_t - hip_below, L = hip - ankle; thigh COM at hip - 0.2 L, shank COM at ankle + 0.2 L.
  // sum m z = m_t z_t + legs (m_th (hip - 0.2 L) + m_sh (ankle + 0.2 L) + m_f foot_c)
  const double M = g.total_mass();
  // With L = z_t - hip_below - ankle: thigh: 0.8 z_t + const, shank: 0.2 z_t + const.
  const double a = g.torso_mass + g.legs * (0.8 * g.thigh_mass + 0.2 * g.shank_mass);
  const double b = g.legs * (g.thigh_mass * (-0.8 * g.hip_below + 0.2 * ankle) +
                             g.shank_mass * (0.8 * ankle - 0.2 * g.hip_below) + g.foot_mass * foot_c);
  g.torso_z = (g.com_height * M - b) / a;
  g.leg_rest = g.torso_z - g.hip_below - ankle;
  return g;
}

std::string robot_mjcf(const PhysicsConfig& c, const RobotGeometry& g) {
  const PhysicsOptions& p = c.phys;
  std::string x = "<mujoco model=\"cmpc_physics\">";
  x += "<option timestep=\"" + num(p.dt) + "\" integrator=\"Euler\"/>";
  x += "<size nconmax=\"200\" njmax=\"1000\"/>";
  // condim 3: no torsional or rolling friction, box soles give the 4 corner contacts.
  x += "<default><geom condim=\"3\" contype=\"2\" conaffinity=\"1\" friction=\"" + num(p.friction) +
       " 0.005 0.0001\" solref=\"" + num(p.solref) + " 1\"/><joint armature=\"0.0002\" damping=\"0.002\"/></default>";
  x += "<worldbody>";
  x += "<body name=\"deck\"><joint name=\"deck_x\" type=\"slide\" axis=\"1 0 0\" armature=\"0\" damping=\"0\"/>"
       "<joint name=\"deck_y\" type=\"slide\" axis=\"0 1 0\" armature=\"0\" damping=\"0\"/>"
       "<geom name=\"deck\" type=\"box\" size=\"3 3 0.05\" pos=\"0 0 -0.05\" mass=\"10000\" contype=\"1\" conaffinity=\"2\"/>";
  const int sensors = c.host.plant.accel_count;
  for (int j = 0; j < sensors; ++j)
    x += "<site name=\"accel" + std::to_string(j) + "\" pos=\"" + vec(-0.5 + 0.3 * j, 0.5, 0.0) + "\" size=\"0.01\"/>";
  x += "</body>";
  x += "<body name=\"torso\" pos=\"" + vec(0, 0, g.torso_z) + "\"><freejoint name=\"torso_free\"/>";
  x += "<geom name=\"torso\" type=\"box\" size=\"" + vec(g.torso_half[0], g.torso_half[1], g.torso_half[2]) +
       "\" mass=\"" + num(g.torso_mass) + "\"/>";
  if (g.legs == 1) x += leg(g, 0, 0.0);
  else {
    x += leg(g, 0, -g.hip_y);  // right
    x += leg(g, 1, g.hip_y);   // left
  }
  x += "</body></worldbody><actuator>" + motors(g.legs) +
       "<motor name=\"deck_x\" joint=\"deck_x\"/><motor name=\"deck_y\" joint=\"deck_y\"/></actuator><sensor>";
  for (int j = 0; j < sensors; ++j)
    x += "<accelerometer name=\"accel" + std::to_string(j) + "\" site=\"accel" + std::to_string(j) + "\"/>";
  x += "</sensor></mujoco>";
  return x;
}

}  // namespace cmpc::physics
