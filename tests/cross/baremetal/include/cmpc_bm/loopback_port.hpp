// The plant node's end of the software CAN wire of src/loopback_port.cpp (the loop's end is the
// hal/baremetal port), and the lock-step schedule's virtual time read by cmpc_port_timer_now_ns.
#pragma once
#include <cstdint>

#include "cmpc_hal/can_bus.hpp"
#include "cmpc_hal/can_frame.hpp"

namespace cmpc::bm {

void loopback_set_time(std::int64_t t_ns);
// False when the loop's receive FIFO is full (the frame is lost, counted as an overrun).
bool plant_send(const hal::CanFrame& f);
bool plant_receive(hal::TimestampedFrame& out);

// The plant's end as a hal::CanBus, for tools/common's PlantLink (the plant node's protocol end).
class PlantEndBus final : public hal::CanBus {
 public:
  hal::SendResult send(const hal::CanFrame& f) override {
    if (plant_send(f)) {
      ++stats_.frames_out;
      return hal::SendResult::Sent;
    }
    ++stats_.tx_rejected;
    return hal::SendResult::QueueFull;
  }
  hal::ReceiveResult receive(hal::TimestampedFrame& out) override {
    if (!plant_receive(out)) return hal::ReceiveResult::Empty;
    ++stats_.frames_in;
    return hal::ReceiveResult::Frame;
  }
  bool set_filters(const hal::CanFilter*, std::size_t) override { return true; }  // the wire is the plant's own
  hal::BusState state() const override { return hal::BusState::Active; }
  bool recover() override { return true; }
  const hal::CanBusStats& stats() const override { return stats_; }

 private:
  hal::CanBusStats stats_{};
};

}  // namespace cmpc::bm
