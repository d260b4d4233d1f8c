// The plant node: the simulator's plant (lip_plant.hpp's RK4) and scenario (surface_motion.hpp) on
// both axes behind a CAN bus. Each period it publishes the robot state and the accelerometers
// (several, with noise, bias and dropouts when asked) at t_k, takes the latest ZMP setpoint and
// integrates over [t_k, t_k + dt) with it held. Used by cmpc-plant (SocketCAN) and cmpc-sil
// (in-memory bus, lock-step).
#pragma once
#include <cstdint>

#include "cmpc_hal/can_bus.hpp"
#include "cmpc_hal/can_protocol.hpp"
#include "cmpc_sil/host_config.hpp"
#include "cmpc_sim/lip_plant.hpp"
#include "cmpc_sim/surface_motion.hpp"
#include "cmpc_tools/accel_noise.hpp"
#include "cmpc_tools/plant_link.hpp"

namespace cmpc::sil {

// The plant node's counters: its protocol link's (tools/common plant_link.hpp).
using PlantCounters = tools::PlantLinkCounters;

class PlantNode {
 public:
  PlantNode(const HostConfig& c, hal::CanBus& bus);

  // Sends the supervisor's heartbeat (first), RobotStateX, RobotStateY and the accelerometers for
  // tick k (t_k = k dt). states_last: the accelerometers before the states, so that proto::kBurstEnd
  // (RobotStateY) ends the period's burst (a lock-step firmware releases its tick on it).
  void publish(std::int64_t k, bool states_last = false);
  // Drains the bus; the latest usable ZmpSetpoint becomes the applied ZMP. True when one came.
  bool consume(std::int64_t now_ns);
  // consume() in two parts, for a caller that waits on the bus within one period: drain without
  // counting the period, then count it once (a period without a setpoint when got is false).
  bool receive_pending(std::int64_t now_ns) { return link_.receive_pending(now_ns); }
  void end_period(bool got) { link_.end_period(got); }
  // Integrates both axes over [t_k, t_k + dt) with the applied ZMP held.
  void advance(std::int64_t k);

  const sim::PlantState& state(int axis) const { return x_[axis & 1]; }
  double surface_acc(int axis, double t) const { return motion_[axis & 1].acceleration(t); }
  double applied_zmp(int axis) const { return link_.zmp(axis); }
  double dt() const { return dt_; }
  const PlantCounters& counters() const { return link_.counters(); }
  // The latest ControllerStatus frame (has_status false before the first).
  bool has_status() const { return link_.has_status(); }
  const proto::ControllerStatusMsg& status() const { return link_.status(); }
  // The latest usable ZmpSetpoint frame as received (its Hold and Stop bits too).
  const proto::ZmpSetpointMsg& last_setpoint() const { return link_.last_setpoint(); }
  // The plant node doubles as the supervisor in host runs: one command, and the heartbeat that
  // publish() sends while the supervisor is on (PlantOptions::supervisor), asking to walk while
  // enable_request is set.
  bool send_supervisor(proto::SupervisorCommand c) { return link_.send_supervisor(c); }
  void set_heartbeat(bool on) { heartbeat_on_ = on; }
  // The accelerometers' frames off (a sensor bus gone) or on again.
  void set_accelerometers(bool on) { accel_on_ = on; }
  void set_enable_request(bool on) { enable_request_ = on; }
  // A restarted supervisor: its alive counters start again at `counter`.
  void restart_supervisor(std::uint8_t counter) { link_.restart_supervisor(counter); }

 private:
  PlantOptions opt_;
  sim::SurfaceMotion motion_[2];
  sim::PlantState x_[2];
  double dt_ = 0.01, omega_ = 1.0;
  int substeps_ = 10;
  tools::AccelNoise accel_noise_;
  tools::PlantLink link_;
  bool heartbeat_on_ = true;
  bool accel_on_ = true;
  bool enable_request_ = true;
};

}  // namespace cmpc::sil
