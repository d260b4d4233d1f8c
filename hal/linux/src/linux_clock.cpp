#include "cmpc_hal/linux_clock.hpp"

#include <cerrno>
#include <ctime>

namespace cmpc::hal {

std::int64_t LinuxMonotonicClock::now_ns() const {
  timespec ts{};
  // CLOCK_MONOTONIC cannot fail on Linux; a zeroed ts would still never go backwards per call.
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

bool LinuxMonotonicClock::sleep_until(std::int64_t deadline_ns) {
  if (deadline_ns < 0) return true;
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(deadline_ns / 1000000000LL);
  ts.tv_nsec = static_cast<long>(deadline_ns % 1000000000LL);
  // clock_nanosleep returns the error number itself, not -1/errno.
  const int rc = clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
  return rc == 0 || now_ns() >= deadline_ns;
}

}  // namespace cmpc::hal
