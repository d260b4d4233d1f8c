// cmpc-fw --can IFACE --config ROBOT.toml [--set key=value]... [--rt] [--priority P] [--cpu N]
//         [--duration S]            run the firmware loop on SocketCAN (CLOCK_MONOTONIC deadlines)
// cmpc-fw --config ROBOT.toml [--set key=value]... --print-config     print what it would run with
// cmpc-fw --help-config                                              list the configuration keys
// The configuration is the FIRMWARE's (firmware/include/cmpc_fw/robot_config.hpp; the commented
// example is config/robot-nao.toml): every key range-checked, the disturbance bounds required.
// --rt: SCHED_FIFO at --priority (default realtime.priority, 50), memory locked and the stack
// prefaulted before the first tick; --cpu pins the process; each only warns when not permitted.
// Under systemd (Type=notify, WatchdogSec=) it sends READY=1 and WATCHDOG=1 at half the interval.
// Prints one summary line at exit (SIGINT/SIGTERM or --duration): ticks, missed periods, overruns,
// faults, tick compute median/p99/max and the period as it happened (median and max of the time
// between releases, and of |that - dt|, the jitter).
// Exit codes: 0 done, 1 run error, 2 bad option or configuration (one line naming the key and the
// file), 3 CAN interface missing or unusable.
#include <sched.h>

#include <CLI/CLI.hpp>

#include <cstdio>
#include <string>
#include <vector>

#include "cmpc_fw_linux/fw_config.hpp"
#include "cmpc_fw_linux/fw_runner.hpp"
#include "cmpc_hal/can_link.hpp"
#include "cmpc_hal/linux_clock.hpp"
#include "cmpc_hal/socketcan_bus.hpp"

namespace {

using cmpc::fw::host::kExitNoInterface;
using cmpc::fw::host::kExitOk;
using cmpc::fw::host::kExitUsage;

struct Options {
  std::string iface, config;
  std::vector<std::string> sets;
  bool rt = false, print_config = false, help_config = false;
  int priority = 0, cpu = -1;
  double duration = 0.0;
};

// Parses argv; returns -1 to go on, else the exit code (after one line on stderr, or --help).
int parse(int argc, char** argv, Options& o) {
  CLI::App app{"cmpc-fw: the CMPC firmware loop on SocketCAN"};
  app.add_option("--can", o.iface, "CAN interface, e.g. can0 or vcan0");
  app.add_option("--config", o.config, "the firmware's TOML file (e.g. config/robot-nao.toml)");
  app.add_option("--set", o.sets, "key=value over the file, e.g. safety.heartbeat_timeout_ms=200; repeatable");
  app.add_flag("--print-config", o.print_config, "print the configuration it would run with (TOML, units) and exit");
  app.add_flag("--help-config", o.help_config, "list every configuration key with its default and exit");
  app.add_flag("--rt", o.rt, "SCHED_FIFO, mlockall and a prefaulted stack (warnings when not permitted)");
  app.add_option("--priority", o.priority, "SCHED_FIFO priority with --rt, 1..99 (default realtime.priority, 50)")
      ->check(CLI::Range(1, 99));
  app.add_option("--cpu", o.cpu, "pin to this CPU (default realtime.cpu; a warning when not permitted)")
      ->check(CLI::Range(0, CPU_SETSIZE - 1));
  app.add_option("--duration", o.duration, "seconds to run (default: until SIGINT/SIGTERM)")->check(CLI::NonNegativeNumber);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    std::fprintf(stderr, "cmpc-fw: %s\n", e.what());
    return kExitUsage;
  }
  if (o.help_config) return -1;
  if (!cmpc::fw::host::valid_duration(o.duration)) {
    std::fprintf(stderr, "cmpc-fw: --duration: must be a number of seconds in [0, %.3g]\n", cmpc::fw::host::kMaxDurationS);
    return kExitUsage;
  }
  if (o.config.empty()) {
    std::fprintf(stderr, "cmpc-fw: --config is required (the firmware's TOML file, e.g. config/robot-nao.toml)\n");
    return kExitUsage;
  }
  if (!o.print_config && o.iface.empty()) {
    std::fprintf(stderr, "cmpc-fw: --can is required (a CAN interface, e.g. can0)\n");
    return kExitUsage;
  }
  // The options are keys of the configuration: --print-config shows them too.
  if (app.count("--priority")) o.sets.push_back("realtime.priority=" + std::to_string(o.priority));
  if (app.count("--cpu")) o.sets.push_back("realtime.cpu=" + std::to_string(o.cpu));
  return -1;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  if (const int rc = parse(argc, argv, o); rc >= 0) return rc;
  if (o.help_config) {
    std::fputs(cmpc::fw::host::keys_help().c_str(), stdout);
    return kExitOk;
  }
  cmpc::fw::RobotConfig cfg;
  const cmpc::fw::host::ConfigLoad load = cmpc::fw::host::load_robot_config(o.config, o.sets, cfg);
  if (!load.ok) {
    std::fprintf(stderr, "cmpc-fw: %s\n", load.error.c_str());
    return kExitUsage;
  }
  if (!cmpc::fw::host::built_for(cfg)) {
    std::fprintf(stderr, "cmpc-fw: %s: horizon.N: this firmware is built for N in {%s} with C1's n = %d (got N = %d, n = %d)\n",
                 o.config.c_str(), cmpc::fw::kFirmwareHorizonsText, cmpc::fw::kFirmwareContingency, cfg.horizon.N,
                 cfg.horizon.n);
    return kExitUsage;
  }
  if (cmpc::fw::period_ns(cfg) == 0) {
    std::fprintf(stderr, "cmpc-fw: %s: horizon.T_c: T_c / N must be a whole number of nanoseconds\n", o.config.c_str());
    return kExitUsage;
  }
  if (o.print_config) {
    std::fputs(cmpc::fw::host::to_toml(cfg).c_str(), stdout);
    return std::fflush(stdout) == 0 ? kExitOk : cmpc::fw::host::kExitRunError;
  }
  cmpc::hal::SocketCanOpenResult opened = cmpc::hal::SocketCanBus::open(o.iface.c_str());
  if (!opened.ok()) {
    char line[160];
    std::fprintf(stderr, "cmpc-fw: %s\n", cmpc::hal::describe(opened, line, sizeof line));
    return kExitNoInterface;
  }
  // How the link is set up (bit rate, restart-ms), or a warning when it will not recover by itself.
  char setup_line[256];
  if (cmpc::hal::describe_link_setup(opened.bus.link(), o.iface.c_str(), setup_line, sizeof setup_line) != nullptr)
    std::fprintf(stderr, "cmpc-fw: %s\n", setup_line);
  cmpc::fw::host::pin_cpu(cfg.realtime.cpu, "cmpc-fw");
  cmpc::fw::host::install_stop_handlers();
  cmpc::hal::LinuxMonotonicClock clock;
  cmpc::fw::host::RunOptions ro;
  ro.duration_s = o.duration;
  ro.realtime = o.rt;
  ro.bus_name = opened.bus.interface_name();
  return cmpc::fw::host::run_configured(opened.bus, clock, clock, cfg, ro);
}
