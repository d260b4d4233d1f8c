// A monotonic clock with absolute-time sleep: the only notion of time the firmware loop has.
// Backends: CLOCK_MONOTONIC on Linux, a fake clock for tests and lock-step runs, a board timer.
#pragma once
#include <cstdint>

namespace cmpc::hal {

class MonotonicClock {
 public:
  virtual ~MonotonicClock() = default;

  // Nanoseconds since an arbitrary fixed origin; never decreases.
  virtual std::int64_t now_ns() const = 0;

  // Returns at or after `deadline_ns` (at once when it has passed). False when the sleep was cut
  // short (signal) before the deadline; the caller decides whether to sleep again.
  virtual bool sleep_until(std::int64_t deadline_ns) = 0;
};

}  // namespace cmpc::hal
