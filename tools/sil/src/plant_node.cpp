#include "cmpc_sil/plant_node.hpp"

#include <cmath>

namespace cmpc::sil {

PlantNode::PlantNode(const HostConfig& c, hal::CanBus& bus)
    : opt_(c.plant),
      motion_{sim::SurfaceMotion(c.sim.scenario, Axis::X, c.sim.run_duration() + c.sim.T_c),
              sim::SurfaceMotion(c.sim.scenario, Axis::Y, c.sim.run_duration() + c.sim.T_c)},
      dt_(c.sim.dt()),
      omega_(std::sqrt(c.sim.g / c.sim.l)),
      substeps_(c.sim.substeps),
      accel_noise_(c.plant.noise, c.plant.dropout, c.plant.seed),
      link_(c.loop.protocol, bus),
      heartbeat_on_(c.plant.supervisor) {}

void PlantNode::publish(std::int64_t k, bool states_last) {
  const double t = static_cast<double>(k) * dt_;
  const double com[2] = {x_[0].com, x_[1].com};
  const double vel[2] = {x_[0].com_vel, x_[1].com_vel};
  if (heartbeat_on_) link_.send_heartbeat(enable_request_);
  if (!states_last) link_.send_states(com, vel);
  for (int i = 0; accel_on_ && i < opt_.accel_count; ++i) {
    double ax = motion_[0].acceleration(t), ay = motion_[1].acceleration(t);
    if (!accel_noise_.apply(opt_.bias[i], ax, ay)) {
      link_.count_accel_dropout();
      continue;
    }
    link_.send_accel(static_cast<std::uint8_t>(i), ax, ay);
  }
  if (states_last) link_.send_states(com, vel);
}

bool PlantNode::consume(std::int64_t now_ns) { return link_.consume(now_ns); }

void PlantNode::advance(std::int64_t k) {
  const double t = static_cast<double>(k) * dt_;
  for (int a = 0; a < 2; ++a) {
    x_[a] = sim::integrate_tick(x_[a], link_.zmp(a), t, dt_, substeps_, omega_, motion_[a]);
  }
}

}  // namespace cmpc::sil
