// The lock-step harness of the host-loop tests (tests/vm, scripts/host_loop.sh): the SocketCAN bus
// behind a buffer that a period's burst from cmpc-plant --lockstep fills, and a clock on the tick's
// nominal time whose sleep waits for that burst. cmpc-fw-lockstep runs the firmware's own loop
// (firmware/linux's run_loop) on these two, so that both processes count the same ticks however
// slow a tick is (emulation). It is a test backend: the flight executable cmpc-fw has none of it.
#pragma once
#include <poll.h>

#include <array>
#include <cstddef>
#include <cstdint>

#include "cmpc_hal/can_bus.hpp"
#include "cmpc_hal/clock.hpp"
#include "cmpc_hal/can_protocol.hpp"
#include "cmpc_hal/linux_clock.hpp"
#include "cmpc_hal/socketcan_bus.hpp"

namespace cmpc::sil {

// The SocketCAN bus behind a ring of Capacity received frames: what both lock-step buses below
// share (the buffer, waiting for the socket, and the rest of hal::CanBus passed through).
template <std::size_t Capacity>
class BufferedSocketBus : public hal::CanBus {
 public:
  hal::SendResult send(const hal::CanFrame& f) override { return bus_.send(f); }
  bool set_filters(const hal::CanFilter* f, std::size_t n) override { return bus_.set_filters(f, n); }
  hal::BusState state() const override { return bus_.state(); }
  bool recover() override { return bus_.recover(); }
  const hal::CanBusStats& stats() const override { return bus_.stats(); }

 protected:
  BufferedSocketBus(hal::SocketCanBus& bus, const proto::ProtocolConfig& protocol) : bus_(bus), protocol_(protocol) {}
  bool full() const { return count_ == buf_.size(); }
  // One frame from the socket into the ring, stamped stamp_ns when one is given (>= 0); false: none
  // waiting, or the ring is full.
  bool take(hal::TimestampedFrame& f, std::int64_t stamp_ns = -1) {
    if (full() || bus_.receive(f) != hal::ReceiveResult::Frame) return false;
    if (stamp_ns >= 0) f.rx_time_ns = stamp_ns;
    buf_[(head_ + count_++) % buf_.size()] = f;
    return true;
  }
  // The oldest buffered frame (false: none).
  bool pop(hal::TimestampedFrame& out) {
    if (count_ == 0) return false;
    out = buf_[head_];
    head_ = (head_ + 1) % buf_.size();
    --count_;
    return true;
  }
  void clear() { head_ = count_ = 0; }
  // Waits for the socket until the deadline (real clock), at most 1 ms past it.
  void wait_readable(std::int64_t left_ns) {
    pollfd p{bus_.native_handle(), POLLIN, 0};
    (void)poll(&p, 1, static_cast<int>(left_ns / 1000000 + 1));
  }

  hal::SocketCanBus& bus_;
  proto::ProtocolConfig protocol_;

 private:
  std::array<hal::TimestampedFrame, Capacity> buf_{};
  std::size_t head_ = 0, count_ = 0;
};

// Frames buffered until the trigger frame (proto::is_burst_end: the plant's burst ends with
// RobotStateY; a remote frame with its identifier is none), handed to the loop stamped with the
// tick's nominal time.
class LockstepBus final : public BufferedSocketBus<256> {
 public:
  LockstepBus(hal::SocketCanBus& bus, const proto::ProtocolConfig& protocol) : BufferedSocketBus(bus, protocol) {}
  // Reads the socket into the buffer until the trigger frame, a full buffer, the deadline (real
  // clock) or `stop` returns true.
  template <typename Stop>
  bool wait_burst(const hal::LinuxMonotonicClock& real, std::int64_t deadline_ns, Stop stop) {
    for (;;) {
      hal::TimestampedFrame f;
      while (take(f))
        if (proto::is_burst_end(protocol_, f.frame)) return true;
      if (full()) return true;  // a full buffer: let the loop drain it
      const std::int64_t left = deadline_ns - real.now_ns();
      if (left <= 0 || stop()) return false;
      wait_readable(left);
    }
  }
  void set_now(std::int64_t now_ns) { now_ns_ = now_ns; }
  hal::ReceiveResult receive(hal::TimestampedFrame& out) override {
    if (!pop(out)) return hal::ReceiveResult::Empty;
    out.rx_time_ns = now_ns_;
    return hal::ReceiveResult::Frame;
  }

 private:
  std::int64_t now_ns_ = 0;
};

// The planner node's socket in cmpc-plant --lockstep, so that at period k it reads what cmpc-sil's
// planner reads: the frames up to the controller's tick k-1, that tick's PlanStatus included, each
// stamped with the nominal time of the period it came in (cmpc-sil's clock: tick j's frames at
// j dt). The controller sends PlanStatus after its ControllerStatus, so the plant's wait for the
// status does not order it: wait_plan_status() reads this socket until it has come.
class LockstepPlannerBus final : public BufferedSocketBus<512> {
 public:
  LockstepPlannerBus(hal::SocketCanBus& bus, const proto::ProtocolConfig& protocol) : BufferedSocketBus(bus, protocol) {}
  // Reads the socket into the buffer, each frame stamped stamp_ns, until a PlanStatus frame came
  // (true), the buffer is full, the deadline (real clock) passed or `stop` returns true (false).
  template <typename Stop>
  bool wait_plan_status(const hal::LinuxMonotonicClock& real, std::int64_t deadline_ns, std::int64_t stamp_ns, Stop stop) {
    const std::uint32_t id = proto::can_id(protocol_, proto::Message::PlanStatus);
    for (;;) {
      hal::TimestampedFrame f;
      while (take(f, stamp_ns))
        if (f.frame.flags == 0 && f.frame.id == id) return true;
      const std::int64_t left = deadline_ns - real.now_ns();
      if (full() || left <= 0 || stop()) return false;
      wait_readable(left);
    }
  }
  // Forgets what was read (the start handshake's tick, which cmpc-sil's run has not).
  void discard() { clear(); }
  hal::ReceiveResult receive(hal::TimestampedFrame& out) override {
    return pop(out) ? hal::ReceiveResult::Frame : hal::ReceiveResult::Empty;
  }
};

// Nominal time; sleeping until a release waits for the plant's burst instead. The first release
// comes at once (a waiting tick whose status frame is the start handshake).
template <typename Stop>
class LockstepClock final : public hal::MonotonicClock {
 public:
  LockstepClock(LockstepBus& bus, std::int64_t timeout_ns, Stop stop) : bus_(bus), timeout_ns_(timeout_ns), stop_(stop) {}
  std::int64_t now_ns() const override { return now_ns_; }
  bool sleep_until(std::int64_t deadline_ns) override {
    if (first_) first_ = false;
    else if (!bus_.wait_burst(real_, real_.now_ns() + timeout_ns_, stop_) && !stop_()) ++timeouts_;
    if (deadline_ns > now_ns_) now_ns_ = deadline_ns;
    bus_.set_now(now_ns_);
    return true;
  }
  std::uint64_t timeouts() const { return timeouts_; }

 private:
  LockstepBus& bus_;
  hal::LinuxMonotonicClock real_;
  std::int64_t timeout_ns_;
  Stop stop_;
  std::int64_t now_ns_ = 0;
  bool first_ = true;
  std::uint64_t timeouts_ = 0;
};

}  // namespace cmpc::sil
