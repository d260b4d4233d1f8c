#include "cmpc_sil/plant_node.hpp"

#include <cmath>

namespace cmpc::sil {

PlantNode::PlantNode(const HostConfig& c, hal::CanBus& bus)
    : bus_(bus),
      protocol_(c.loop.protocol),
      opt_(c.plant),
      motion_{sim::SurfaceMotion(c.sim.scenario, Axis::X, c.sim.run_duration() + c.sim.T_c),
              sim::SurfaceMotion(c.sim.scenario, Axis::Y, c.sim.run_duration() + c.sim.T_c)},
      dt_(c.sim.dt()),
      omega_(std::sqrt(c.sim.g / c.sim.l)),
      substeps_(c.sim.substeps),
      rng_(c.plant.seed),
      rx_(c.loop.protocol),
      heartbeat_on_(c.plant.supervisor) {}

double PlantNode::gaussian() {
  // Box-Muller on two uniforms in (0, 1].
  const double u1 = 1.0 - rng_.unit(), u2 = rng_.unit();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}

void PlantNode::publish(std::int64_t k, bool states_last) {
  const double t = static_cast<double>(k) * dt_;
  hal::CanFrame f;
  auto send = [&](proto::EncodeStatus es) {
    if (es != proto::EncodeStatus::Ok) {
      ++counters_.encode_failures;
      return;
    }
    if (bus_.send(f) == hal::SendResult::Sent) ++counters_.frames_sent;
    else ++counters_.send_failures;
  };
  auto send_states = [&] {
    for (int a = 0; a < 2; ++a) {
      proto::RobotStateMsg m;
      m.axis = a == 0 ? proto::Axis::X : proto::Axis::Y;
      m.com_position_m = x_[a].com;
      m.com_velocity_mps = x_[a].com_vel;
      const proto::EncodeStatus es = proto::encode(protocol_, m, tx_.take(proto::message_of(m.axis)), f);
      if (es != proto::EncodeStatus::Ok) {
        ++counters_.state_encode_failures;
        if (counters_.first_state_failure_k < 0) counters_.first_state_failure_k = k;
      }
      send(es);
    }
  };
  if (heartbeat_on_) {
    proto::SupervisorHeartbeatMsg hb;
    hb.enable_request = enable_request_;
    send(proto::encode(protocol_, hb, tx_.take(proto::Message::SupervisorHeartbeat), f));
  }
  if (!states_last) send_states();
  for (int i = 0; accel_on_ && i < opt_.accel_count; ++i) {
    const bool noisy = opt_.noise > 0.0 || opt_.dropout > 0.0;
    if (opt_.dropout > 0.0 && rng_.chance(opt_.dropout)) {
      ++counters_.accel_dropouts;
      continue;
    }
    proto::SurfaceAccelMsg m;
    m.sensor = static_cast<std::uint8_t>(i);
    m.accel_x_mps2 = motion_[0].acceleration(t) + opt_.bias[i];
    m.accel_y_mps2 = motion_[1].acceleration(t) + opt_.bias[i];
    if (noisy && opt_.noise > 0.0) {
      m.accel_x_mps2 += opt_.noise * gaussian();
      m.accel_y_mps2 += opt_.noise * gaussian();
    }
    send(proto::encode(protocol_, m, tx_.take(proto::accel_message(m.sensor)), f));
  }
  if (states_last) send_states();
}

bool PlantNode::send_supervisor(proto::SupervisorCommand c) {
  hal::CanFrame f;
  proto::SupervisorCommandMsg m;
  m.command = c;
  if (proto::encode(protocol_, m, tx_.take(proto::Message::SupervisorCommand), f) != proto::EncodeStatus::Ok) return false;
  return bus_.send(f) == hal::SendResult::Sent;
}

void PlantNode::restart_supervisor(std::uint8_t counter) {
  // A fresh sender's counters: take() until the given value comes next.
  for (const proto::Message m : {proto::Message::SupervisorCommand, proto::Message::SupervisorHeartbeat}) {
    tx_.reset(m, counter);
  }
}

bool PlantNode::consume(std::int64_t now_ns) {
  const bool got = receive_pending(now_ns);
  end_period(got);
  return got;
}

bool PlantNode::receive_pending(std::int64_t now_ns) {
  bool got = false;
  hal::TimestampedFrame f;
  for (int budget = 0; budget < 1024; ++budget) {
    const hal::ReceiveResult r = bus_.receive(f);
    if (r != hal::ReceiveResult::Frame) break;
    proto::DecodedFrame d;
    const proto::RxVerdict v = rx_.receive(f, d);
    if (!v.usable()) {
      ++counters_.rx_rejected;
      continue;
    }
    proto::ZmpSetpointMsg sp;
    proto::ControllerStatusMsg st;
    if (proto::unpack(d, st)) {
      status_ = st;
      has_status_ = true;
      ++counters_.statuses;
    } else if (proto::unpack(d, sp)) {
      zmp_[0] = sp.x_m;
      zmp_[1] = sp.y_m;
      setpoint_ = sp;
      ++counters_.setpoints;
      got = true;
    }
  }
  rx_.poll(now_ns);
  return got;
}

void PlantNode::advance(std::int64_t k) {
  const double t = static_cast<double>(k) * dt_;
  for (int a = 0; a < 2; ++a) x_[a] = sim::integrate_tick(x_[a], zmp_[a], t, dt_, substeps_, omega_, motion_[a]);
}

}  // namespace cmpc::sil
