// The lock-step runs' one trigger: the plant node ends each period's burst with this message
// (PlantNode::publish with states_last), so a lock-step firmware (cmpc-fw-lockstep) releases its
// tick on it and a replay of such a log (cmpc-replay --lockstep) ticks on it.
#pragma once
#include "cmpc_hal/can_protocol.hpp"

namespace cmpc::sil {

inline constexpr proto::Message kBurstEnd = proto::Message::RobotStateY;

inline bool is_burst_end(const proto::ProtocolConfig& pc, const hal::CanFrame& f) {
  return !f.extended() && f.id == proto::can_id(pc, kBurstEnd);
}

}  // namespace cmpc::sil
