// cmpc-fw --can IFACE --config FILE [--set key=value]... [--rt] [--cpu N] [--duration S]
// The firmware loop on a Linux board or host: SocketCAN, CLOCK_MONOTONIC absolute sleeps. --rt
// asks for SCHED_FIFO and mlockall, --cpu pins the process: each only warns when not permitted.
// Prints one summary line at exit (SIGINT/SIGTERM or --duration): ticks, missed periods, overruns,
// faults, tick compute median/p99/max (the loop's histogram: 1 us bins to 20 ms, a quantile past
// that shows the max) and the period as it happened (median and max of the time between releases,
// and of |that - dt|, the jitter; 10 us bins to 1 s).
// --lockstep (with cmpc-plant --lockstep): a tick is released by the plant's burst (its
// RobotStateY frame, sent last) instead of the clock, or after --lockstep-timeout-ms without one;
// the loop's own clock is then the tick's nominal time (tick k at k dt), which the frames it reads
// are stamped with, so the controllers' tick equals the plant's period whatever a tick costs.
// The loop is the same; only its bus and clock are wrapped. Its overruns and missed periods then
// count nothing: the compute and period figures are of the real clock.
// Exit codes: 0 done, 1 start-up failure of the loop, 2 bad option or config, 3 CAN interface
// missing or unusable.
#include <poll.h>
#include <sched.h>
#include <sys/mman.h>

#include <CLI/CLI.hpp>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "cmpc_fw/compute_stats.hpp"
#include "cmpc_fw/control_loop.hpp"
#include "cmpc_hal/linux_clock.hpp"
#include "cmpc_hal/socketcan_bus.hpp"
#include "cmpc_sil/host_config.hpp"
#include "cmpc_sim/scenario_runner.hpp"

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

// Lock-step: the SocketCAN bus behind a buffer that a period's burst fills, its frames stamped with
// the tick's nominal time.
class LockstepBus final : public cmpc::hal::CanBus {
 public:
  LockstepBus(cmpc::hal::SocketCanBus& bus, std::uint32_t trigger_id) : bus_(bus), trigger_id_(trigger_id) {}
  // Reads the socket into the buffer until the trigger frame or the deadline (real clock), or a stop.
  bool wait_burst(const cmpc::hal::LinuxMonotonicClock& real, std::int64_t deadline_ns) {
    for (;;) {
      cmpc::hal::TimestampedFrame f;
      while (count_ < buf_.size() && bus_.receive(f) == cmpc::hal::ReceiveResult::Frame) {
        buf_[(head_ + count_++) % buf_.size()] = f;
        if (!f.frame.extended() && f.frame.id == trigger_id_) return true;
      }
      if (count_ == buf_.size()) return true;  // a full buffer: let the loop drain it
      const std::int64_t left = deadline_ns - real.now_ns();
      if (left <= 0 || g_stop) return false;
      pollfd p{bus_.native_handle(), POLLIN, 0};
      (void)poll(&p, 1, static_cast<int>(left / 1000000 + 1));
    }
  }
  void set_now(std::int64_t now_ns) { now_ns_ = now_ns; }
  cmpc::hal::SendResult send(const cmpc::hal::CanFrame& f) override { return bus_.send(f); }
  cmpc::hal::ReceiveResult receive(cmpc::hal::TimestampedFrame& out) override {
    if (count_ == 0) return cmpc::hal::ReceiveResult::Empty;
    out = buf_[head_];
    out.rx_time_ns = now_ns_;
    head_ = (head_ + 1) % buf_.size();
    --count_;
    return cmpc::hal::ReceiveResult::Frame;
  }
  bool set_filters(const cmpc::hal::CanFilter* f, std::size_t n) override { return bus_.set_filters(f, n); }
  cmpc::hal::BusState state() const override { return bus_.state(); }
  bool recover() override { return bus_.recover(); }
  const cmpc::hal::CanBusStats& stats() const override { return bus_.stats(); }

 private:
  cmpc::hal::SocketCanBus& bus_;
  std::uint32_t trigger_id_;
  std::array<cmpc::hal::TimestampedFrame, 256> buf_{};
  std::size_t head_ = 0, count_ = 0;
  std::int64_t now_ns_ = 0;
};

// Lock-step: nominal time; sleeping until a release waits for the plant's burst instead. The first
// release comes at once (a waiting tick whose status frame is the start handshake).
class LockstepClock final : public cmpc::hal::MonotonicClock {
 public:
  LockstepClock(LockstepBus& bus, std::int64_t timeout_ns) : bus_(bus), timeout_ns_(timeout_ns) {}
  std::int64_t now_ns() const override { return now_ns_; }
  bool sleep_until(std::int64_t deadline_ns) override {
    if (first_) first_ = false;
    else if (!bus_.wait_burst(real_, real_.now_ns() + timeout_ns_) && !g_stop) ++timeouts_;
    if (deadline_ns > now_ns_) now_ns_ = deadline_ns;
    bus_.set_now(now_ns_);
    return true;
  }
  std::uint64_t timeouts() const { return timeouts_; }

 private:
  LockstepBus& bus_;
  cmpc::hal::LinuxMonotonicClock real_;
  std::int64_t timeout_ns_;
  std::int64_t now_ns_ = 0;
  bool first_ = true;
  std::uint64_t timeouts_ = 0;
};

// Periods and their jitter: the loop's histogram type with 10 us bins up to 1 s (a stall under
// emulation is far past the loop's 20 ms compute histogram), one overflow bin; median and max
// without storing samples.
using PeriodStats = cmpc::fw::ComputeStatsT<100000, 10000>;

struct RunOptions {
  double duration_s = 0.0;
  bool lockstep = false;
  std::int64_t lockstep_timeout_ns = 0;
};

template <typename Controller>
int run(cmpc::hal::SocketCanBus& socket_bus, const cmpc::sil::HostConfig& hc, const RunOptions& ro) {
  cmpc::hal::LinuxMonotonicClock real;
  LockstepBus lockstep_bus(socket_bus, cmpc::proto::can_id(hc.loop.protocol, cmpc::proto::Message::RobotStateY));
  LockstepClock lockstep_clock(lockstep_bus, ro.lockstep_timeout_ns);
  cmpc::hal::CanBus& bus = ro.lockstep ? static_cast<cmpc::hal::CanBus&>(lockstep_bus) : socket_bus;
  cmpc::hal::MonotonicClock& clock = ro.lockstep ? static_cast<cmpc::hal::MonotonicClock&>(lockstep_clock) : real;
  const double duration_s = ro.duration_s;
  // All of the loop's memory, once, before the first tick.
  auto loop = std::make_unique<cmpc::fw::ControlLoop<Controller>>(bus, clock, real);
  auto period_stats = std::make_unique<PeriodStats>();
  auto jitter_stats = std::make_unique<PeriodStats>();
  const cmpc::fw::LoopStatus s = loop->configure(hc.loop);
  if (s != cmpc::fw::LoopStatus::Ok) {
    std::fprintf(stderr, "cmpc-fw: the loop refused the configuration: %s\n", cmpc::fw::to_string(s));
    return 2;
  }
  const auto max_ticks = duration_s > 0.0
                             ? static_cast<std::int64_t>(duration_s * 1e9 / static_cast<double>(loop->period_ns()))
                             : -1;
  loop->start();
  if (!loop->filters_installed())
    std::fprintf(stderr, "cmpc-fw: warning: %s refused the receive filters: every frame on the bus reaches the loop\n",
                 socket_bus.interface_name());
  std::uint64_t fault_ticks = 0;
  std::uint16_t flags_seen = 0;
  std::int64_t last_release = -1;
  for (std::int64_t n = 0; !g_stop && (max_ticks < 0 || n < max_ticks); ++n) {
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
    const cmpc::fw::TickReport& r = loop->complete();
    if (r.flags != 0) ++fault_ticks;
    flags_seen = static_cast<std::uint16_t>(flags_seen | r.flags);
  }
  char lock_note[96] = "";
  if (ro.lockstep)
    std::snprintf(lock_note, sizeof lock_note, "; lock-step on the plant's frames (%llu timeouts; missed periods and overruns not counted)",
                  static_cast<unsigned long long>(lockstep_clock.timeouts()));
  const auto& c = loop->counters();
  // The bus as the controller saw it (what a board's fault handling lives on).
  const cmpc::hal::CanBusStats& b = socket_bus.stats();
  char bus_note[256];
  std::snprintf(bus_note, sizeof bus_note,
                "; bus %s %s: error frames %llu, warning %llu passive %llu bus-off %llu, TEC %u REC %u, recoveries %llu "
                "(%llu attempts), sends refused %llu, rx overflows %llu",
                socket_bus.interface_name(), cmpc::hal::to_string(socket_bus.state()),
                static_cast<unsigned long long>(b.error_frames), static_cast<unsigned long long>(b.warning_events),
                static_cast<unsigned long long>(b.passive_events), static_cast<unsigned long long>(b.bus_off_events),
                static_cast<unsigned>(b.tx_error_counter), static_cast<unsigned>(b.rx_error_counter),
                static_cast<unsigned long long>(b.recoveries), static_cast<unsigned long long>(c.recovery_attempts),
                static_cast<unsigned long long>(b.tx_rejected), static_cast<unsigned long long>(b.rx_overflows));
  const auto& sc = loop->schedule();
  const auto& cs = loop->compute();
  std::printf("cmpc-fw: ticks %llu, missed periods %llu, overruns %llu, fault ticks %llu (flags 0x%04x), safe-mode "
              "entries %llu, setpoints %llu, frames in %llu rejected %llu, tick compute median %.1f us p99 %.1f us max "
              "%.1f us; period median %.1f us max %.1f us (dt %.1f us), jitter |period - dt| median %.1f us max %.1f "
              "us%s%s\n",
              static_cast<unsigned long long>(c.ticks), static_cast<unsigned long long>(sc.missed_periods),
              static_cast<unsigned long long>(sc.overruns), static_cast<unsigned long long>(fault_ticks),
              static_cast<unsigned>(flags_seen), static_cast<unsigned long long>(c.safe_mode_entries),
              static_cast<unsigned long long>(c.setpoints_sent), static_cast<unsigned long long>(c.frames_received),
              static_cast<unsigned long long>(c.frames_rejected), static_cast<double>(cs.quantile_ns(0.5)) / 1e3,
              static_cast<double>(cs.quantile_ns(0.99)) / 1e3, static_cast<double>(cs.max_ns()) / 1e3,
              static_cast<double>(period_stats->quantile_ns(0.5)) / 1e3, static_cast<double>(period_stats->max_ns()) / 1e3,
              static_cast<double>(loop->period_ns()) / 1e3, static_cast<double>(jitter_stats->quantile_ns(0.5)) / 1e3,
              static_cast<double>(jitter_stats->max_ns()) / 1e3, lock_note, bus_note);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"cmpc-fw: the CMPC firmware loop on SocketCAN"};
  std::string iface, config;
  std::vector<std::string> sets;
  bool rt = false;
  int cpu = -1;
  double duration = 0.0;
  bool lockstep = false;
  int lockstep_timeout_ms = 2000;
  app.add_option("--can", iface, "CAN interface, e.g. can0 or vcan0")->required();
  app.add_option("--config", config, "simulator TOML file (model, horizon, gait, bounds, controller)")->required();
  app.add_option("--set", sets, "section.key=value (also firmware.*), repeatable");
  app.add_flag("--rt", rt, "SCHED_FIFO priority 80 and mlockall (warnings when not permitted)");
  app.add_option("--cpu", cpu, "pin to this CPU (a warning when not permitted)");
  app.add_option("--duration", duration, "seconds to run (default: until SIGINT/SIGTERM)");
  app.add_flag("--lockstep", lockstep, "release each tick on the plant's frames (with cmpc-plant --lockstep)");
  app.add_option("--lockstep-timeout-ms", lockstep_timeout_ms, "lock-step: longest wait for the plant's frames, ms")
      ->check(CLI::Range(1, 60000));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    std::fprintf(stderr, "cmpc-fw: %s\n", e.what());
    return 2;
  }
  if (cpu < -1 || cpu >= CPU_SETSIZE || (app.count("--cpu") && cpu < 0)) {
    std::fprintf(stderr, "cmpc-fw: --cpu %d: not a CPU number (0..%d)\n", cpu, CPU_SETSIZE - 1);
    return 2;
  }
  if (!(duration >= 0.0)) {
    std::fprintf(stderr, "cmpc-fw: --duration must be >= 0 s\n");
    return 2;
  }
  cmpc::sil::HostConfig hc;
  try {
    hc = cmpc::sil::load_host_config(config, sets);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cmpc-fw: %s\n", e.what());
    return 2;
  }
  const std::vector<cmpc::sim::ControllerKind> ids = {cmpc::sil::firmware_controller(hc.sim)};
  if (!((hc.sim.N == 100 || hc.sim.N == 20) && (hc.sim.n == 1 || ids[0] == cmpc::sim::ControllerKind::Regular))) {
    std::fprintf(stderr, "cmpc-fw: horizon.N: cmpc-fw is built for N = 20 or 100 with n = 1 (got N = %d, n = %d)\n",
                 hc.sim.N, hc.sim.n);
    return 2;
  }
  cmpc::hal::SocketCanOpenResult opened = cmpc::hal::SocketCanBus::open(iface.c_str());
  if (!opened.ok()) {
    char line[160];
    std::fprintf(stderr, "cmpc-fw: %s\n", cmpc::hal::describe(opened, line, sizeof line));
    return 3;
  }
  char setup_line[256];
  if (cmpc::hal::describe_link_setup(opened.bus.link(), iface.c_str(), setup_line, sizeof setup_line) != nullptr)
    std::fprintf(stderr, "cmpc-fw: %s\n", setup_line);
  if (cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(cpu, &set);
    if (sched_setaffinity(0, sizeof set, &set) != 0)
      std::fprintf(stderr, "cmpc-fw: warning: --cpu %d not applied: %s\n", cpu, std::strerror(errno));
  }
  if (rt) {
    sched_param sp{};
    sp.sched_priority = 80;
    if (sched_setscheduler(0, SCHED_FIFO, &sp) != 0)
      std::fprintf(stderr, "cmpc-fw: warning: SCHED_FIFO not applied: %s\n", std::strerror(errno));
  }
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  // mlockall after the loop's memory exists would be ideal; MCL_FUTURE covers it either way.
  if (rt && mlockall(MCL_CURRENT | MCL_FUTURE) != 0)
    std::fprintf(stderr, "cmpc-fw: warning: mlockall not applied: %s\n", std::strerror(errno));
  RunOptions ro;
  ro.duration_s = duration;
  ro.lockstep = lockstep;
  ro.lockstep_timeout_ns = static_cast<std::int64_t>(lockstep_timeout_ms) * 1000000;
  const bool c1 = ids[0] == cmpc::sim::ControllerKind::Contingency;
  if (hc.sim.N == 100)
    return c1 ? run<cmpc::ContingencyAxisController<double, 100, 1>>(opened.bus, hc, ro)
              : run<cmpc::RegularAxisController<double, 100>>(opened.bus, hc, ro);
  return c1 ? run<cmpc::ContingencyAxisController<double, 20, 1>>(opened.bus, hc, ro)
            : run<cmpc::RegularAxisController<double, 20>>(opened.bus, hc, ro);
}
