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
#include "cmpc_tools/splitmix64.hpp"

namespace cmpc::sil {

struct PlantCounters {
  std::uint64_t frames_sent = 0;
  std::uint64_t send_failures = 0;
  std::uint64_t encode_failures = 0;
  std::uint64_t state_encode_failures = 0;  // of which RobotState frames: the plant's state left what
                                            // the protocol carries (ComPosition, ComVelocity ranges)
  std::int64_t first_state_failure_k = -1;  // the period of the first one, -1: none
  std::uint64_t accel_dropouts = 0;
  std::uint64_t setpoints = 0;      // usable setpoint frames received
  std::uint64_t rx_rejected = 0;    // frames failing decode or E2E
  std::uint64_t periods_without_setpoint = 0;
  std::uint64_t statuses = 0;       // usable ControllerStatus frames received
};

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
  bool receive_pending(std::int64_t now_ns);
  void end_period(bool got) {
    if (!got) ++counters_.periods_without_setpoint;
  }
  // Integrates both axes over [t_k, t_k + dt) with the applied ZMP held.
  void advance(std::int64_t k);

  const sim::PlantState& state(int axis) const { return x_[axis & 1]; }
  double surface_acc(int axis, double t) const { return motion_[axis & 1].acceleration(t); }
  double applied_zmp(int axis) const { return zmp_[axis & 1]; }
  double dt() const { return dt_; }
  const PlantCounters& counters() const { return counters_; }
  // The latest ControllerStatus frame (has_status false before the first).
  bool has_status() const { return has_status_; }
  const proto::ControllerStatusMsg& status() const { return status_; }
  // The latest usable ZmpSetpoint frame as received (its Hold and Stop bits too).
  const proto::ZmpSetpointMsg& last_setpoint() const { return setpoint_; }
  // The plant node doubles as the supervisor in host runs: one command, and the heartbeat that
  // publish() sends while the supervisor is on (PlantOptions::supervisor), asking to walk while
  // enable_request is set.
  bool send_supervisor(proto::SupervisorCommand c);
  void set_heartbeat(bool on) { heartbeat_on_ = on; }
  // The accelerometers' frames off (a sensor bus gone) or on again.
  void set_accelerometers(bool on) { accel_on_ = on; }
  void set_enable_request(bool on) { enable_request_ = on; }
  // A restarted supervisor: its alive counters start again at `counter`.
  void restart_supervisor(std::uint8_t counter);

 private:
  double gaussian();

  hal::CanBus& bus_;
  proto::ProtocolConfig protocol_;
  PlantOptions opt_;
  sim::SurfaceMotion motion_[2];
  sim::PlantState x_[2];
  double zmp_[2] = {0.0, 0.0};
  double dt_ = 0.01, omega_ = 1.0;
  int substeps_ = 10;
  tools::SplitMix64 rng_;
  proto::SenderCounters tx_{};
  proto::ProtocolReceiver rx_;
  PlantCounters counters_{};
  proto::ControllerStatusMsg status_{};
  proto::ZmpSetpointMsg setpoint_{};
  bool has_status_ = false;
  bool heartbeat_on_ = true;
  bool accel_on_ = true;
  bool enable_request_ = true;
};

}  // namespace cmpc::sil
