// std::chrono::steady_clock as a hal::MonotonicClock: the timing clock of lock-step host runs
// (the schedule there is a FakeClock, which never moves during a tick).
#pragma once
#include <time.h>

#include <chrono>
#include <thread>

#include "cmpc_hal/clock.hpp"

namespace cmpc::sil {

class SteadyClock final : public hal::MonotonicClock {
 public:
  std::int64_t now_ns() const override {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
  }
  bool sleep_until(std::int64_t deadline_ns) override {
    std::this_thread::sleep_until(std::chrono::steady_clock::time_point(std::chrono::nanoseconds(deadline_ns)));
    return true;
  }
};

// The calling thread's CPU time: tick compute figures that a preempted tick on a shared machine
// does not inflate. sleep_until is not meaningful on it (returns at once).
class ThreadCpuClock final : public hal::MonotonicClock {
 public:
  std::int64_t now_ns() const override {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
  }
  bool sleep_until(std::int64_t) override { return true; }
};

}  // namespace cmpc::sil
