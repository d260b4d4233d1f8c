// The bare-metal backend: CanBus and MonotonicClock over a board's CAN peripheral and timer,
// through the port functions of baremetal_port.h. No OS, no heap, no exceptions, no RTTI; only
// <cstdint>/<cstddef>, so it compiles with -ffreestanding.
#pragma once
#include <cstddef>
#include <cstdint>

#include "cmpc_hal/can_bus.hpp"
#include "cmpc_hal/clock.hpp"

namespace cmpc::hal {

class BareMetalCanBus final : public CanBus {
 public:
  // Starts the peripheral; false (state Down) when the port refused.
  [[nodiscard]] bool open(std::uint32_t bitrate);

  SendResult send(const CanFrame& frame) override;
  // Drains error frames on the way (counted, state updated); returns the first data frame.
  ReceiveResult receive(TimestampedFrame& out) override;
  bool set_filters(const CanFilter* filters, std::size_t count) override;
  BusState state() const override { return state_; }
  bool recover() override;
  const CanBusStats& stats() const override { return stats_; }

 private:
  void refresh_status();

  CanBusStats stats_{};
  BusState state_ = BusState::Down;
  std::uint32_t last_overruns_ = 0;
  bool opened_ = false;
};

class BareMetalClock final : public MonotonicClock {
 public:
  std::int64_t now_ns() const override;
  // Idles (cmpc_port_idle) until the deadline; never cut short.
  bool sleep_until(std::int64_t deadline_ns) override;
};

}  // namespace cmpc::hal
