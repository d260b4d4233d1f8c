#include "cmpc_physics/physics_node.hpp"

namespace cmpc::physics {

PhysicsNode::PhysicsNode(const PhysicsConfig& c, hal::CanBus& bus, LeggedPlant& plant)
    : plant_(plant),
      opt_(c.host.plant),
      steps_per_tick_(c.steps_per_tick),
      accel_noise_(c.host.plant.noise, c.host.plant.dropout, c.host.plant.seed),
      link_(c.host.loop.protocol, bus) {}

// The supervisor's heartbeat first (the node doubles as the supervisor, as tools/sil's plant node
// does: the enable handshake completes at tick 0), the accelerometers, the states last: a lock-step
// firmware releases its tick on proto::kBurstEnd (RobotStateY).
void PhysicsNode::publish(std::int64_t k) {
  (void)k;
  if (opt_.supervisor) link_.send_heartbeat(true);
  for (int i = 0; i < opt_.accel_count; ++i) {
    double ax = plant_.accel_reading(i, 0), ay = plant_.accel_reading(i, 1);
    if (!accel_noise_.apply(opt_.bias[i], ax, ay)) {
      link_.count_accel_dropout();
      continue;
    }
    if (i == 0) {
      published_accel_[0] = ax;
      published_accel_[1] = ay;
    }
    link_.send_accel(static_cast<std::uint8_t>(i), ax, ay);
  }
  for (int a = 0; a < 2; ++a) {
    published_[a][0] = plant_.com(a);
    published_[a][1] = plant_.com_vel(a);
    link_.send_state(a, published_[a][0], published_[a][1]);
  }
}

bool PhysicsNode::consume(std::int64_t now_ns) { return link_.consume(now_ns); }

}  // namespace cmpc::physics
