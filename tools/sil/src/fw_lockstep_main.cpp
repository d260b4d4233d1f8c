// cmpc-fw-lockstep --can IFACE --config ROBOT.toml [--set key=value]... [--duration S]
//                  [--lockstep-timeout-ms MS]
// The firmware loop of cmpc-fw (firmware/linux's run_loop, the same firmware configuration file)
// behind the lock-step harness (cmpc_sil/lockstep_socketcan.hpp), for the host-loop tests with
// cmpc-plant --lockstep: a tick is released by the plant's burst (its RobotStateY frame, sent last)
// instead of the clock, or after --lockstep-timeout-ms without one; the loop's clock is the tick's
// nominal time (tick k at k dt), which the frames it reads are stamped with, so the controllers'
// tick equals the plant's period whatever a tick costs. Overruns and missed periods then count
// nothing; the compute and period figures are of the real clock. A test harness, not firmware.
// Exit codes as cmpc-fw's: 0 done, 1 run error, 2 bad option or configuration, 3 CAN interface.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <string>
#include <vector>

#include "cmpc_fw_linux/fw_config.hpp"
#include "cmpc_fw_linux/fw_runner.hpp"
#include "cmpc_hal/can_protocol.hpp"
#include "cmpc_sil/lockstep_socketcan.hpp"
#include "cmpc_tools/cli.hpp"

int main(int argc, char** argv) {
  namespace host = cmpc::fw::host;
  CLI::App app{"cmpc-fw-lockstep: the firmware loop released by cmpc-plant --lockstep's frames (a test harness)"};
  std::string iface, config;
  std::vector<std::string> sets;
  double duration = 0.0;
  int timeout_ms = 2000;
  app.add_option("--can", iface, "CAN interface, e.g. vcan0")->required();
  app.add_option("--config", config, "the firmware's TOML file (as cmpc-fw's)")->required();
  app.add_option("--set", sets, "key=value over the file; repeatable");
  app.add_option("--duration", duration, "seconds to run (default: until SIGINT/SIGTERM)")->check(CLI::NonNegativeNumber);
  app.add_option("--lockstep-timeout-ms", timeout_ms, "longest wait for the plant's frames, ms")->check(CLI::Range(1, 60000));
  if (const int rc = cmpc::tools::parse_or_exit(app, argc, argv, "cmpc-fw-lockstep: "); rc >= 0) return rc;
  if (!host::valid_duration(duration)) {
    std::fprintf(stderr, "cmpc-fw-lockstep: --duration: must be a number of seconds in [0, %.3g]\n", host::kMaxDurationS);
    return host::kExitUsage;
  }
  cmpc::fw::RobotConfig cfg;
  const host::ConfigLoad load = host::load_robot_config(config, sets, cfg);
  if (!load.ok) {
    std::fprintf(stderr, "cmpc-fw-lockstep: %s\n", load.error.c_str());
    return host::kExitUsage;
  }
  if (!host::built_for(cfg)) {
    std::fprintf(stderr, "cmpc-fw-lockstep: %s: horizon.N: built for N in {%s} with C1's n = %d\n", config.c_str(),
                 cmpc::fw::kFirmwareHorizonsText, cmpc::fw::kFirmwareContingency);
    return host::kExitUsage;
  }
  cmpc::hal::SocketCanOpenResult opened = cmpc::hal::SocketCanBus::open(iface.c_str());
  if (!opened.ok()) {
    char line[160];
    std::fprintf(stderr, "cmpc-fw-lockstep: %s\n", cmpc::hal::describe(opened, line, sizeof line));
    return host::kExitNoInterface;
  }
  host::install_stop_handlers();
  cmpc::proto::ProtocolConfig pc{};
  pc.base_id = cfg.bus.base_id;
  cmpc::sil::LockstepBus bus(opened.bus, pc);
  auto stop = [] { return host::stop_requested(); };
  cmpc::sil::LockstepClock<decltype(stop)> clock(bus, static_cast<std::int64_t>(timeout_ms) * 1000000, stop);
  cmpc::hal::LinuxMonotonicClock real;
  host::RunOptions ro;
  ro.name = "cmpc-fw-lockstep";
  ro.duration_s = duration;
  ro.bus_name = opened.bus.interface_name();
  ro.note = [&clock] {
    return "; lock-step on the plant's frames (" + std::to_string(clock.timeouts()) +
           " timeouts; missed periods and overruns not counted)";
  };
  return host::run_configured(bus, clock, real, cfg, ro);
}
