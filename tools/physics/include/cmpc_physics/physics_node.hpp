// The physics node: the MuJoCo plant (legged_plant.hpp) behind the project's CAN protocol, the
// counterpart of tools/sil's LIP plant node. Each controller period it publishes RobotStateX/Y (the
// whole robot's COM position and velocity in the deck frame) and the deck's accelerometers (MuJoCo
// sensors, with the plant node's noise, bias and dropout options: plant.*), takes the latest
// ZmpSetpoint and advances the physics over the period in 1 ms steps with it held.
#pragma once
#include <cstdint>

#include "cmpc_hal/can_bus.hpp"
#include "cmpc_hal/can_protocol.hpp"
#include "cmpc_physics/legged_plant.hpp"
#include "cmpc_sil/plant_node.hpp"
#include "cmpc_tools/accel_noise.hpp"
#include "cmpc_tools/plant_link.hpp"

namespace cmpc::physics {

class PhysicsNode {
 public:
  PhysicsNode(const PhysicsConfig& c, hal::CanBus& bus, LeggedPlant& plant);

  // RobotStateX, RobotStateY and the accelerometers for tick k (the plant's current state).
  void publish(std::int64_t k);
  // Drains the bus; the latest usable ZmpSetpoint becomes the applied ZMP. True when one came.
  bool consume(std::int64_t now_ns);
  // Advances the plant over one controller period with the applied ZMP held.
  void advance() { plant_.advance(link_.zmp(0), link_.zmp(1), steps_per_tick_); }
  bool send_supervisor(proto::SupervisorCommand c) { return link_.send_supervisor(c); }

  double applied_zmp(int axis) const { return link_.zmp(axis); }
  double published_com(int axis) const { return published_[axis & 1][0]; }
  double published_com_vel(int axis) const { return published_[axis & 1][1]; }
  double published_accel(int axis) const { return published_accel_[axis & 1]; }
  const sil::PlantCounters& counters() const { return link_.counters(); }

 private:
  LeggedPlant& plant_;
  sil::PlantOptions opt_;
  int steps_per_tick_ = 10;
  double published_[2][2] = {{0, 0}, {0, 0}};
  double published_accel_[2] = {0, 0};
  tools::AccelNoise accel_noise_;
  tools::PlantLink link_;
};

}  // namespace cmpc::physics
