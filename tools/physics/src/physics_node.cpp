#include "cmpc_physics/physics_node.hpp"

#include <cmath>

namespace cmpc::physics {

PhysicsNode::PhysicsNode(const PhysicsConfig& c, hal::CanBus& bus, LeggedPlant& plant)
    : bus_(bus),
      plant_(plant),
      protocol_(c.host.loop.protocol),
      opt_(c.host.plant),
      steps_per_tick_(c.steps_per_tick),
      rng_(c.host.plant.seed),
      rx_(c.host.loop.protocol) {}

double PhysicsNode::gaussian() {
  // Box-Muller on two uniforms in (0, 1], as the LIP plant node draws its noise.
  const double u1 = 1.0 - rng_.unit(), u2 = rng_.unit();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}

void PhysicsNode::send(proto::EncodeStatus es, const hal::CanFrame& f) {
  if (es != proto::EncodeStatus::Ok) {
    ++counters_.encode_failures;
    return;
  }
  if (bus_.send(f) == hal::SendResult::Sent) ++counters_.frames_sent;
  else ++counters_.send_failures;
}

// The accelerometers first, the states last: a lock-step firmware releases its tick on RobotStateY.
void PhysicsNode::publish(std::int64_t k) {
  (void)k;
  hal::CanFrame f;
  for (int i = 0; i < opt_.accel_count; ++i) {
    if (opt_.dropout > 0.0 && rng_.chance(opt_.dropout)) {
      ++counters_.accel_dropouts;
      continue;
    }
    proto::SurfaceAccelMsg m;
    m.sensor = static_cast<std::uint8_t>(i);
    m.accel_x_mps2 = plant_.accel_reading(i, 0) + opt_.bias[i];
    m.accel_y_mps2 = plant_.accel_reading(i, 1) + opt_.bias[i];
    if (opt_.noise > 0.0) {
      m.accel_x_mps2 += opt_.noise * gaussian();
      m.accel_y_mps2 += opt_.noise * gaussian();
    }
    if (i == 0) {
      published_accel_[0] = m.accel_x_mps2;
      published_accel_[1] = m.accel_y_mps2;
    }
    send(proto::encode(protocol_, m, tx_.take(proto::accel_message(m.sensor)), f), f);
  }
  for (int a = 0; a < 2; ++a) {
    proto::RobotStateMsg m;
    m.axis = a == 0 ? proto::Axis::X : proto::Axis::Y;
    m.com_position_m = plant_.com(a);
    m.com_velocity_mps = plant_.com_vel(a);
    published_[a][0] = m.com_position_m;
    published_[a][1] = m.com_velocity_mps;
    send(proto::encode(protocol_, m, tx_.take(proto::message_of(m.axis)), f), f);
  }
}

bool PhysicsNode::send_supervisor(proto::SupervisorCommand c) {
  hal::CanFrame f;
  proto::SupervisorCommandMsg m;
  m.command = c;
  if (proto::encode(protocol_, m, tx_.take(proto::Message::SupervisorCommand), f) != proto::EncodeStatus::Ok) return false;
  return bus_.send(f) == hal::SendResult::Sent;
}

bool PhysicsNode::consume(std::int64_t now_ns) {
  bool got = false;
  hal::TimestampedFrame f;
  for (int budget = 0; budget < 1024; ++budget) {
    if (bus_.receive(f) != hal::ReceiveResult::Frame) break;
    proto::DecodedFrame d;
    if (!rx_.receive(f, d).usable()) {
      ++counters_.rx_rejected;
      continue;
    }
    proto::ZmpSetpointMsg sp;
    proto::ControllerStatusMsg st;
    if (proto::unpack(d, st)) {
      ++counters_.statuses;
    } else if (proto::unpack(d, sp)) {
      zmp_[0] = sp.x_m;
      zmp_[1] = sp.y_m;
      ++counters_.setpoints;
      got = true;
    }
  }
  rx_.poll(now_ns);
  if (!got) ++counters_.periods_without_setpoint;
  return got;
}

}  // namespace cmpc::physics
