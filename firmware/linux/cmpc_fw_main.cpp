// cmpc-fw --can IFACE --config FILE [--set key=value]... [--rt] [--cpu N] [--duration S]
// The firmware loop on a Linux board or host: SocketCAN, CLOCK_MONOTONIC absolute sleeps. --rt
// asks for SCHED_FIFO and mlockall, --cpu pins the process: each only warns when not permitted.
// Prints one summary line at exit (SIGINT/SIGTERM or --duration).
// Exit codes: 0 done, 1 start-up failure of the loop, 2 bad option or config, 3 CAN interface
// missing or unusable.
#include <sched.h>
#include <sys/mman.h>

#include <CLI/CLI.hpp>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "cmpc_fw/control_loop.hpp"
#include "cmpc_hal/linux_clock.hpp"
#include "cmpc_hal/socketcan_bus.hpp"
#include "cmpc_sil/host_config.hpp"
#include "cmpc_sim/scenario_runner.hpp"

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

template <typename Controller>
int run(cmpc::hal::SocketCanBus& bus, const cmpc::sil::HostConfig& hc, double duration_s) {
  cmpc::hal::LinuxMonotonicClock clock;
  // All of the loop's memory, once, before the first tick.
  auto loop = std::make_unique<cmpc::fw::ControlLoop<Controller>>(bus, clock, clock);
  const cmpc::fw::LoopStatus s = loop->configure(hc.loop);
  if (s != cmpc::fw::LoopStatus::Ok) {
    std::fprintf(stderr, "cmpc-fw: the loop refused the configuration: %s\n", cmpc::fw::to_string(s));
    return 2;
  }
  const auto max_ticks = duration_s > 0.0
                             ? static_cast<std::int64_t>(duration_s * 1e9 / static_cast<double>(loop->period_ns()))
                             : -1;
  loop->start();
  std::uint64_t fault_ticks = 0;
  std::uint16_t flags_seen = 0;
  for (std::int64_t n = 0; !g_stop && (max_ticks < 0 || n < max_ticks); ++n) {
    const cmpc::fw::TickReport& r = loop->step();
    if (r.flags != 0) ++fault_ticks;
    flags_seen = static_cast<std::uint16_t>(flags_seen | r.flags);
  }
  const auto& c = loop->counters();
  const auto& sc = loop->schedule();
  const auto& cs = loop->compute();
  std::printf("cmpc-fw: ticks %llu, missed periods %llu, overruns %llu, fault ticks %llu (flags 0x%04x), safe-mode "
              "entries %llu, setpoints %llu, frames in %llu rejected %llu, tick compute median %.1f us p99 %.1f us max "
              "%.1f us\n",
              static_cast<unsigned long long>(c.ticks), static_cast<unsigned long long>(sc.missed_periods),
              static_cast<unsigned long long>(sc.overruns), static_cast<unsigned long long>(fault_ticks),
              static_cast<unsigned>(flags_seen), static_cast<unsigned long long>(c.safe_mode_entries),
              static_cast<unsigned long long>(c.setpoints_sent), static_cast<unsigned long long>(c.frames_received),
              static_cast<unsigned long long>(c.frames_rejected), static_cast<double>(cs.quantile_ns(0.5)) / 1e3,
              static_cast<double>(cs.quantile_ns(0.99)) / 1e3, static_cast<double>(cs.max_ns()) / 1e3);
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
  app.add_option("--can", iface, "CAN interface, e.g. can0 or vcan0")->required();
  app.add_option("--config", config, "simulator TOML file (model, horizon, gait, bounds, controller)")->required();
  app.add_option("--set", sets, "section.key=value (also firmware.*), repeatable");
  app.add_flag("--rt", rt, "SCHED_FIFO priority 80 and mlockall (warnings when not permitted)");
  app.add_option("--cpu", cpu, "pin to this CPU (a warning when not permitted)");
  app.add_option("--duration", duration, "seconds to run (default: until SIGINT/SIGTERM)");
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
  const std::vector<cmpc::sim::ControllerId> ids = {cmpc::sil::firmware_controller(hc.sim)};
  if (!((hc.sim.N == 100 || hc.sim.N == 20) && (hc.sim.n == 1 || ids[0] == cmpc::sim::ControllerId::C2))) {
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
  const bool c1 = ids[0] == cmpc::sim::ControllerId::C1;
  if (hc.sim.N == 100)
    return c1 ? run<cmpc::ContingencyAxisController<double, 100, 1>>(opened.bus, hc, duration)
              : run<cmpc::RegularAxisController<double, 100>>(opened.bus, hc, duration);
  return c1 ? run<cmpc::ContingencyAxisController<double, 20, 1>>(opened.bus, hc, duration)
            : run<cmpc::RegularAxisController<double, 20>>(opened.bus, hc, duration);
}
