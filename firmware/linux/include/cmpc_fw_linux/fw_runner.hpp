// The firmware loop as a Linux process: real-time set-up, the systemd watchdog, the tick loop and
// its one summary line. cmpc-fw wires it to SocketCAN and CLOCK_MONOTONIC; the lock-step test
// harness (tools/sil's cmpc-fw-lockstep) to its wrapped bus and clock. Nothing here knows where
// the bus or the clock come from.
#pragma once
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <memory>
#include <string>

#include "cmpc_fw/compute_stats.hpp"
#include "cmpc_fw/control_loop.hpp"
#include "cmpc_fw/loop_dispatch.hpp"
#include "cmpc_fw/robot_config.hpp"
#include "cmpc_hal/can_bus.hpp"
#include "cmpc_hal/clock.hpp"

namespace cmpc::fw::host {

// Exit codes of cmpc-fw (and cmpc-fw-lockstep).
enum ExitCode : int { kExitOk = 0, kExitRunError = 1, kExitUsage = 2, kExitNoInterface = 3 };

// SIGINT/SIGTERM set the flag the tick loop polls (the run then ends after the current tick).
void install_stop_handlers();
bool stop_requested();

// --cpu: pins the process (a warning when not permitted). cpu < 0: nothing.
void pin_cpu(int cpu, const char* name);
// --rt, after the loop's memory exists and before its first tick: SCHED_FIFO at `priority`, and
// when lock_memory mlockall(MCL_CURRENT | MCL_FUTURE) and a prefaulted stack. Each step only warns
// when not permitted (an unprivileged run still runs, without the guarantees).
void enter_realtime(const RealtimeSection& rt, const char* name);

// systemd's watchdog over $NOTIFY_SOCKET (sd_notify(3)'s datagram, written by hand): READY=1 once,
// then WATCHDOG=1 at half of $WATCHDOG_USEC. Without $NOTIFY_SOCKET it does nothing. It never
// blocks: a datagram the notify socket cannot take now is dropped (kicks() counts those sent).
class SystemdWatchdog {
 public:
  SystemdWatchdog();
  ~SystemdWatchdog();
  SystemdWatchdog(const SystemdWatchdog&) = delete;
  SystemdWatchdog& operator=(const SystemdWatchdog&) = delete;
  bool active() const { return fd_ >= 0; }
  void ready();
  // After a completed tick: kicks when half the watchdog interval has passed since the last kick.
  void tick(std::int64_t now_ns);
  std::uint64_t kicks() const { return kicks_; }

 private:
  bool send(const char* message);
  int fd_ = -1;
  std::int64_t interval_ns_ = 0;  // half of $WATCHDOG_USEC; 0: no watchdog kicks
  std::int64_t last_ns_ = 0;
  std::uint64_t kicks_ = 0;
  char path_[108] = {};
  unsigned path_len_ = 0;
};

// --duration's range, s (a year): checked by the mains before the run (NaN and inf refused), so
// the tick count below is a defined conversion.
inline constexpr double kMaxDurationS = 3.2e7;
inline bool valid_duration(double s) { return s >= 0.0 && s <= kMaxDurationS; }

struct RunOptions {
  const char* name = "cmpc-fw";
  const char* bus_name = "the bus";  // the interface, in the summary and the filter warning
  double duration_s = 0.0;          // 0: until SIGINT/SIGTERM
  bool realtime = false;            // --rt
  std::function<std::string()> note;  // appended to the summary line (the lock-step harness's)
};

// Periods and their jitter: the loop's histogram type with 10 us bins up to 1 s (a stall under
// emulation is far past the loop's 20 ms compute histogram), one overflow bin.
using PeriodStats = ComputeStatsT<100000, 10000>;

// `note` after the timing figures (the lock-step harness's), then the bus as the controller saw it.
void print_summary(const LoopCounters& c, const ScheduleCounters& sc, const ComputeStats& cs, const PeriodStats& period,
                   const PeriodStats& jitter, std::int64_t period_ns, std::uint64_t fault_ticks, std::uint16_t flags_seen,
                   const std::string& note, const hal::CanBus& bus, const char* bus_name);

// Configures the loop from `cfg`, enters real time, runs until the duration or a stop, prints the
// summary. `clock` releases the ticks; `real` measures compute and the periods as they happened.
template <typename Controller>
int run_loop(hal::CanBus& bus, hal::MonotonicClock& clock, const hal::MonotonicClock& real, const RobotConfig& cfg,
             const RunOptions& o) {
  using Scalar = typename Controller::Scalar;
  // All of the loop's memory, once, before the first tick.
  auto loop = std::make_unique<ControlLoop<Controller>>(bus, clock, real);
  auto period_stats = std::make_unique<PeriodStats>();
  auto jitter_stats = std::make_unique<PeriodStats>();
  const LoopStatus s = loop->configure(to_loop_settings<Scalar>(cfg));
  if (s != LoopStatus::Ok) {
    std::fprintf(stderr, "%s: the loop refused the configuration: %s\n", o.name, to_string(s));
    return kExitUsage;
  }
  const auto max_ticks =
      o.duration_s > 0.0 && valid_duration(o.duration_s) ? static_cast<std::int64_t>(o.duration_s * 1e9 / static_cast<double>(loop->period_ns())) : -1;
  if (o.realtime) enter_realtime(cfg.realtime, o.name);
  SystemdWatchdog watchdog;
  watchdog.ready();
  loop->start();
  if (!loop->filters_installed())
    std::fprintf(stderr, "%s: warning: %s refused the receive filters: every frame on the bus reaches the loop\n", o.name,
                 o.bus_name);
  std::uint64_t fault_ticks = 0;
  std::uint16_t flags_seen = 0;
  std::int64_t last_release = -1;
  for (std::int64_t n = 0; !stop_requested() && (max_ticks < 0 || n < max_ticks); ++n) {
    loop->wait_release();
    // The period as it happened, on the real clock: release to release.
    const std::int64_t released = real.now_ns();
    if (last_release >= 0) {
      const std::int64_t p = released - last_release;
      period_stats->add(p);
      jitter_stats->add(p > loop->period_ns() ? p - loop->period_ns() : loop->period_ns() - p);
    }
    last_release = released;
    loop->run_released();
    const TickReport& r = loop->complete();
    if (r.flags != 0) ++fault_ticks;
    flags_seen = static_cast<std::uint16_t>(flags_seen | r.flags);
    watchdog.tick(real.now_ns());
  }
  print_summary(loop->counters(), loop->schedule(), loop->compute(), *period_stats, *jitter_stats, loop->period_ns(),
                fault_ticks, flags_seen, o.note ? o.note() : std::string(), bus, o.bus_name);
  return kExitOk;
}

// run_loop with the controller `cfg` names (controller.kind, horizon.N, horizon.n), in double.
// Returns kExitUsage with one line when the firmware is not built for it.
inline int run_configured(hal::CanBus& bus, hal::MonotonicClock& clock, const hal::MonotonicClock& real,
                          const RobotConfig& cfg, const RunOptions& o) {
  int rc = kExitUsage;
  const bool built = dispatch_controller<double>(cfg.horizon.kind, cfg.horizon.N, cfg.horizon.n, [&](auto tag) {
    using Controller = typename decltype(tag)::type;
    rc = run_loop<Controller>(bus, clock, real, cfg, o);
  });
  if (!built)
    std::fprintf(stderr, "%s: horizon.N: this firmware is built for N in {%s} with C1's n = %d (got N = %d, n = %d)\n",
                 o.name, kFirmwareHorizonsText, kFirmwareContingency, cfg.horizon.N, cfg.horizon.n);
  return rc;
}

// True when cfg names a controller this firmware is built for (checked before any bus is opened).
inline bool built_for(const RobotConfig& cfg) {
  return dispatch_controller<double>(cfg.horizon.kind, cfg.horizon.N, cfg.horizon.n, [](auto) {});
}

}  // namespace cmpc::fw::host
