// The plant node's end of the software CAN wire of src/loopback_port.cpp (the loop's end is the
// hal/baremetal port), and the lock-step schedule's virtual time read by cmpc_port_timer_now_ns.
#pragma once
#include <cstdint>

#include "cmpc_hal/can_frame.hpp"

namespace cmpc::bm {

void loopback_set_time(std::int64_t t_ns);
// False when the loop's receive FIFO is full (the frame is lost, counted as an overrun).
bool plant_send(const hal::CanFrame& f);
bool plant_receive(hal::TimestampedFrame& out);

}  // namespace cmpc::bm
