// A MonotonicClock that only moves when told: sleep_until jumps to the deadline at once, so a
// lock-step run (firmware tests, simulator in the loop) is deterministic and as fast as the CPU.
#pragma once
#include <cstdint>

#include "cmpc_hal/clock.hpp"

namespace cmpc::hal {

class FakeClock final : public MonotonicClock {
 public:
  explicit FakeClock(std::int64_t start_ns = 0) : now_(start_ns) {}

  std::int64_t now_ns() const override { return now_; }

  // Advances to the deadline (never backwards) and returns true: no sleep is ever cut short.
  bool sleep_until(std::int64_t deadline_ns) override {
    if (deadline_ns > now_) now_ = deadline_ns;
    ++sleeps_;
    return true;
  }

  void advance(std::int64_t ns) {
    if (ns > 0) now_ += ns;
  }
  // Moves to `t_ns` when it is ahead; false (and no change) when it would go back.
  bool set(std::int64_t t_ns) {
    if (t_ns < now_) return false;
    now_ = t_ns;
    return true;
  }
  std::uint64_t sleeps() const { return sleeps_; }

 private:
  std::int64_t now_;
  std::uint64_t sleeps_ = 0;
};

}  // namespace cmpc::hal
