// The plant's end of the CAN protocol, one for every plant node: tools/sil's LIP node (cmpc-sil,
// cmpc-plant), tools/physics' MuJoCo node (cmpc-physics) and the bare-metal test image's node
// (tests/cross/baremetal). It encodes what a plant publishes each period (the supervisor's
// heartbeat and commands, the robot states, the accelerometers), keeps the plant's sender counters
// and receiver, and takes the latest usable ZmpSetpoint and ControllerStatus from the bus.
// Header-only, fixed memory, no heap, no exceptions: it builds for the Cortex-M images too.
// Per call: O(1) per frame sent; receive_pending() reads at most kReceiveBudget frames.
#pragma once
#include <cstdint>

#include "cmpc_hal/can_bus.hpp"
#include "cmpc_hal/can_protocol.hpp"

namespace cmpc::tools {

struct PlantLinkCounters {
  std::uint64_t frames_sent = 0;
  std::uint64_t send_failures = 0;
  std::uint64_t encode_failures = 0;  // values the protocol cannot carry (out of a signal's range)
  std::uint64_t accel_dropouts = 0;   // accelerometer frames skipped on purpose (plant.dropout)
  std::uint64_t setpoints = 0;        // usable setpoint frames received
  std::uint64_t rx_rejected = 0;      // frames failing decode or E2E
  std::uint64_t periods_without_setpoint = 0;
  std::uint64_t statuses = 0;         // usable ControllerStatus frames received
};

class PlantLink {
 public:
  // What the plant node receives: the robot's setpoint and the supervisor's messages (the plant
  // doubles as the supervisor), one E2E monitor each; any other message of the table (a planner's,
  // the controller's plan status) is traffic for another node, passed over uncounted.
  static constexpr proto::MessageSet kReceived =
      proto::messages_received_by(proto::kRobotNode) | proto::messages_received_by(proto::kSupervisorNode);
  using Receiver = proto::ReceiverFor<kReceived>;
  // Frames read per receive_pending() at most: a period's traffic is a handful of frames, so the
  // budget only bounds the work when a bus floods the plant.
  static constexpr int kReceiveBudget = 1024;

  PlantLink(const proto::ProtocolConfig& protocol, hal::CanBus& bus) : bus_(bus), protocol_(protocol), rx_(protocol) {}

  // A new run on the same bus: as constructed (counters, receiver, senders' counters, ZMP zero).
  void reset(const proto::ProtocolConfig& protocol) {
    protocol_ = protocol;
    tx_ = proto::SenderCounters{};
    rx_.configure(protocol);  // in place: a temporary receiver would sit on the caller's stack
    counters_ = PlantLinkCounters{};
    status_ = proto::ControllerStatusMsg{};
    setpoint_ = proto::ZmpSetpointMsg{};
    zmp_[0] = zmp_[1] = 0.0;
    has_status_ = false;
  }

  // The supervisor's periodic heartbeat (EnableRequest = enable_request).
  void send_heartbeat(bool enable_request) {
    proto::SupervisorHeartbeatMsg m;
    m.enable_request = enable_request;
    send(m, proto::Message::SupervisorHeartbeat);
  }
  // RobotStateX (axis 0) or RobotStateY (axis 1): COM position (m) and velocity (m/s).
  void send_state(int axis, double com_m, double com_vel_mps) {
    proto::RobotStateMsg m;
    m.axis = axis == 0 ? proto::Axis::X : proto::Axis::Y;
    m.com_position_m = com_m;
    m.com_velocity_mps = com_vel_mps;
    send(m, proto::message_of(m.axis));
  }
  void send_states(const double com_m[2], const double com_vel_mps[2]) {
    for (int a = 0; a < 2; ++a) send_state(a, com_m[a], com_vel_mps[a]);
  }
  // Accelerometer `sensor`'s reading of the surface (m/s^2, both axes).
  void send_accel(std::uint8_t sensor, double ax_mps2, double ay_mps2) {
    proto::SurfaceAccelMsg m;
    m.sensor = sensor;
    m.accel_x_mps2 = ax_mps2;
    m.accel_y_mps2 = ay_mps2;
    send(m, proto::accel_message(sensor));
  }
  void count_accel_dropout() { ++counters_.accel_dropouts; }

  // One sporadic SupervisorCommand; true when the bus took it.
  bool send_supervisor(proto::SupervisorCommand c) {
    proto::SupervisorCommandMsg m;
    m.command = c;
    hal::CanFrame f;
    if (proto::encode(protocol_, m, tx_.take(proto::Message::SupervisorCommand), f) != proto::EncodeStatus::Ok) return false;
    return bus_.send(f) == hal::SendResult::Sent;
  }
  // A restarted supervisor: its alive counters start again at `counter`.
  void restart_supervisor(std::uint8_t counter) {
    for (const proto::Message m : {proto::Message::SupervisorCommand, proto::Message::SupervisorHeartbeat}) {
      tx_.reset(m, counter);
    }
  }

  // Drains the bus without counting the period: the latest usable ZmpSetpoint becomes the applied
  // ZMP, the latest ControllerStatus is kept. True when a setpoint came.
  bool receive_pending(std::int64_t now_ns) {
    bool got = false;
    hal::TimestampedFrame f;
    for (int budget = 0; budget < kReceiveBudget; ++budget) {
      if (bus_.receive(f) != hal::ReceiveResult::Frame) break;
      proto::DecodedFrame d;
      const proto::RxVerdict v = rx_.receive(f, d);
      if (v.status == proto::DecodeStatus::NotReceived) continue;  // another node's message
      if (!v.usable()) {
        ++counters_.rx_rejected;
        continue;
      }
      got = take(d) || got;
    }
    rx_.poll(now_ns);
    return got;
  }
  // Counts the period once (a period without a setpoint when got is false).
  void end_period(bool got) {
    if (!got) ++counters_.periods_without_setpoint;
  }
  bool consume(std::int64_t now_ns) {
    const bool got = receive_pending(now_ns);
    end_period(got);
    return got;
  }

  double zmp(int axis) const { return zmp_[axis & 1]; }
  const PlantLinkCounters& counters() const { return counters_; }
  bool has_status() const { return has_status_; }
  const proto::ControllerStatusMsg& status() const { return status_; }
  const proto::ZmpSetpointMsg& last_setpoint() const { return setpoint_; }

 private:
  template <class Msg>
  void send(const Msg& m, proto::Message id) {
    hal::CanFrame f;
    if (proto::encode(protocol_, m, tx_.take(id), f) != proto::EncodeStatus::Ok) {
      ++counters_.encode_failures;
      return;
    }
    if (bus_.send(f) == hal::SendResult::Sent) ++counters_.frames_sent;
    else ++counters_.send_failures;
  }
  // A usable frame: a status is kept, a setpoint applied. True for a setpoint.
  bool take(const proto::DecodedFrame& d) {
    proto::ControllerStatusMsg st;
    proto::ZmpSetpointMsg sp;
    if (proto::unpack(d, st)) {
      status_ = st;
      has_status_ = true;
      ++counters_.statuses;
      return false;
    }
    if (!proto::unpack(d, sp)) return false;
    zmp_[0] = sp.x_m;
    zmp_[1] = sp.y_m;
    setpoint_ = sp;
    ++counters_.setpoints;
    return true;
  }

  hal::CanBus& bus_;
  proto::ProtocolConfig protocol_;
  proto::SenderCounters tx_{};
  Receiver rx_;
  PlantLinkCounters counters_{};
  proto::ControllerStatusMsg status_{};
  proto::ZmpSetpointMsg setpoint_{};
  double zmp_[2] = {0.0, 0.0};
  bool has_status_ = false;
};

}  // namespace cmpc::tools
