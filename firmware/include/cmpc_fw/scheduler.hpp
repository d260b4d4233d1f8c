// Fixed-rate release times on absolute deadlines of a monotonic clock: release k is
// start + k * period, never "now + period", so jitter does not accumulate. After a stall the
// loop does not burst to catch up: periods whose release already passed are counted as missed and
// the schedule re-anchors on the latest due release.
#pragma once
#include <cstdint>

#include "cmpc_fw/int_math.hpp"
#include "cmpc_hal/clock.hpp"

namespace cmpc::fw {

struct ScheduleCounters {
  std::uint64_t releases = 0;          // ticks released
  std::uint64_t missed_periods = 0;    // releases skipped after a stall (never run)
  std::uint64_t overruns = 0;          // ticks that ended after their deadline
  std::uint64_t interrupted_sleeps = 0;
  std::uint32_t consecutive_overruns = 0;  // reset by a tick that ends in time
};

class FixedRateScheduler {
 public:
  // period_ns > 0; budget_ns in (0, period_ns]: a tick overruns when it ends later than
  // release + budget (budget_ns <= 0 means the whole period).
  bool configure(std::int64_t period_ns, std::int64_t budget_ns) {
    if (period_ns <= 0) return false;
    period_ns_ = period_ns;
    budget_ns_ = budget_ns > 0 && budget_ns <= period_ns ? budget_ns : period_ns;
    return true;
  }

  // The first release is at `start_ns` (tick 0).
  void start(std::int64_t start_ns) {
    start_ns_ = start_ns;
    next_index_ = 0;
  }

  // Sleeps until the next release and returns its tick index (release = start + index * period).
  // Woken late by more than a period, it skips to the latest due release and counts the rest.
  std::int64_t wait(hal::MonotonicClock& clock) {
    std::int64_t due = release_ns(next_index_);
    while (!clock.sleep_until(due)) ++counters_.interrupted_sleeps;
    const std::int64_t now = clock.now_ns();
    if (now - due >= period_ns_) {
      // Both positive here; divmod_u64: no runtime-library division on a 32-bit target.
      const auto skip = static_cast<std::int64_t>(
          divmod_u64(static_cast<std::uint64_t>(now - due), static_cast<std::uint64_t>(period_ns_)).quotient);
      counters_.missed_periods += static_cast<std::uint64_t>(skip);
      next_index_ += skip;
    }
    current_index_ = next_index_;
    ++next_index_;
    ++counters_.releases;
    return current_index_;
  }

  // Marks the end of the current tick at `end_ns`; true when it overran its deadline.
  bool finish(std::int64_t end_ns) {
    const bool late = end_ns > release_ns(current_index_) + budget_ns_;
    if (late) {
      ++counters_.overruns;
      ++counters_.consecutive_overruns;
    } else {
      counters_.consecutive_overruns = 0;
    }
    return late;
  }

  void clear_consecutive() { counters_.consecutive_overruns = 0; }

  std::int64_t release_ns(std::int64_t index) const { return start_ns_ + index * period_ns_; }
  std::int64_t current_index() const { return current_index_; }
  std::int64_t period_ns() const { return period_ns_; }
  const ScheduleCounters& counters() const { return counters_; }

 private:
  std::int64_t period_ns_ = 1;
  std::int64_t budget_ns_ = 1;
  std::int64_t start_ns_ = 0;
  std::int64_t next_index_ = 0;
  std::int64_t current_index_ = 0;
  ScheduleCounters counters_{};
};

}  // namespace cmpc::fw
