// cmpc-replay LOG --config FILE [--set ...] --out DIR: feeds a candump log through the controller
// offline and writes the setpoints it would have sent (DIR/setpoints.csv). With the controller's
// own setpoints in the log it prints the largest difference and fails above --tolerance.
// --lockstep: the log of a cmpc-fw-lockstep run (ticks released by the plant's RobotStateY
// frames, not by the clock; see cmpc_sil/replay.hpp).
// Exit codes: 0 reproduced (every logged setpoint compared, none beyond the tolerance), 1 a
// difference above the tolerance, a logged setpoint with no replayed counterpart, nothing compared
// (no setpoint of the controller in the log) or a run error, 2 bad option, config or log (a line
// that is not candump -L, timestamps going backwards, a gap or span beyond the replay's bounds, no
// frame of the protocol at the firmware's base id, a setpoint frame of the firmware's that does not
// decode), 130 SIGINT/SIGTERM (nothing written).
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "cmpc_sil/replay.hpp"
#include "cmpc_sim/scenario_runner.hpp"
#include "cmpc_tools/interrupt.hpp"

namespace {
bool stop_requested() { return cmpc::tools::interrupted(); }
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"cmpc-replay: a candump log through the firmware controller, offline"};
  std::string log_path, config, out, fw_config;
  std::vector<std::string> sets;
  double tolerance = 0.0;
  bool lockstep = false;
  app.add_option("LOG", log_path, "candump -L log (e.g. cmpc-sil's bus.log)")->required();
  app.add_option("--config", config, "simulator TOML file (default: the built-in paper config)");
  app.add_option("--set", sets, "section.key=value (also firmware.*), repeatable");
  app.add_option("--fw-config", fw_config, "the firmware side from this firmware TOML file (e.g. config/robot-nao.toml) "
                                          "instead of the simulator's translated config");
  app.add_option("--out", out, "output directory for setpoints.csv")->required();
  app.add_flag("--lockstep", lockstep, "the log of a cmpc-fw-lockstep run: ticks on the plant's RobotStateY frames");
  app.add_option("--tolerance", tolerance, "largest accepted setpoint difference, m, finite and >= 0 (default 0: bit for bit)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    std::fprintf(stderr, "cmpc-replay: %s\n", e.what());
    return 2;
  }
  if (!(std::isfinite(tolerance) && tolerance >= 0.0)) {
    std::fprintf(stderr, "cmpc-replay: --tolerance: must be a finite number of metres >= 0, got %g\n", tolerance);
    return 2;
  }
  std::error_code ec;
  if (std::filesystem::exists(out, ec) && !std::filesystem::is_directory(out, ec)) {
    std::fprintf(stderr, "cmpc-replay: --out %s: exists and is not a directory\n", out.c_str());
    return 2;
  }
  cmpc::sil::HostConfig hc;
  std::vector<cmpc::hal::TimestampedFrame> log;
  try {
    hc = cmpc::sil::load_host_config(config, sets, fw_config);
    log = cmpc::sil::read_bus_log(log_path);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cmpc-replay: %s\n", e.what());
    return 2;
  }
  cmpc::tools::install_interrupt_handlers(cmpc::tools::InterruptMode::Poll);
  const cmpc::sim::ControllerKind id = cmpc::sil::firmware_controller(hc.sim);
  try {
    const cmpc::sil::ReplayResult r = cmpc::sil::replay_log(hc, id, log, lockstep, stop_requested);
    if (r.undecodable > 0) {
      // The controller's own setpoints that cannot be read cannot be compared: a damaged log.
      std::fprintf(stderr, "cmpc-replay: %s: %zu of the log's %zu setpoint frames (id 0x%03X) could not be decoded "
                   "(the first: frame %zu, %s); they cannot be compared\n", log_path.c_str(), r.undecodable,
                   r.undecodable + r.logged.size(),
                   static_cast<unsigned>(cmpc::proto::can_id(hc.loop.protocol, cmpc::proto::Message::ZmpSetpoint)),
                   r.first_undecodable_frame, cmpc::proto::to_string(r.first_undecodable_status));
      return 2;
    }
    std::filesystem::create_directories(out);
    cmpc::sil::write_setpoints_csv(out + "/setpoints.csv", r.replayed);
    if (r.replayed.empty()) {
      std::fprintf(stderr, "cmpc-replay: the controller sent no setpoint over the log's %lld ticks: nothing to compare\n",
                   static_cast<long long>(r.ticks));
      return 1;
    }
    std::printf("%zu setpoints replayed, %zu in the log, %zu compared, %zu unmatched: largest difference %.3g m "
                "(tolerance %.3g m)\n",
                r.replayed.size(), r.logged.size(), r.compared, r.unmatched, r.max_difference, tolerance);
    if (r.compared == 0) {
      std::fprintf(stderr, "cmpc-replay: nothing compared: the log holds %s (setpoints.csv has the %zu replayed ones)\n",
                   r.logged.empty() ? "no setpoint of the controller's" : "no setpoint the replay sent too",
                   r.replayed.size());
      return 1;
    }
    if (r.unmatched > 0 || r.max_difference > tolerance) {
      std::fprintf(stderr, "cmpc-replay: setpoints differ from the log's (%zu of %zu unmatched, largest difference %.3g m)\n",
                   r.unmatched, r.logged.size(), r.max_difference);
      return 1;
    }
  } catch (const cmpc::sil::ReplayInterrupted&) {
    std::fprintf(stderr, "cmpc-replay: interrupted (signal %d): nothing written\n", cmpc::tools::interrupt_signal());
    return cmpc::tools::kExitInterrupted;
  } catch (const cmpc::sil::BadLog& e) {
    std::fprintf(stderr, "cmpc-replay: %s: %s\n", log_path.c_str(), e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cmpc-replay: %s\n", e.what());
    return 1;
  }
  return 0;
}
