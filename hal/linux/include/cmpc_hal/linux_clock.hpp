// MonotonicClock on Linux: CLOCK_MONOTONIC, absolute sleeps with clock_nanosleep(TIMER_ABSTIME),
// so that a fixed-rate loop does not drift by its own compute time.
#pragma once
#include <cstdint>

#include "cmpc_hal/clock.hpp"

namespace cmpc::hal {

class LinuxMonotonicClock final : public MonotonicClock {
 public:
  std::int64_t now_ns() const override;
  // False when a signal cut the sleep short before the deadline.
  bool sleep_until(std::int64_t deadline_ns) override;
};

}  // namespace cmpc::hal
