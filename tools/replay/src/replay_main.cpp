// cmpc-replay LOG --config FILE [--set ...] --out DIR: feeds a candump log through the controller
// offline and writes the setpoints it would have sent (DIR/setpoints.csv). With the controller's
// own setpoints in the log it prints the largest difference and fails above --tolerance.
// --lockstep: the log of a cmpc-fw-lockstep run (ticks released by the plant's RobotStateY
// frames, not by the clock; see cmpc_sil/replay.hpp).
// Exit codes: 0 reproduced (or nothing to compare), 1 difference above the tolerance or a run
// error, 2 bad option, config or log.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "cmpc_sil/replay.hpp"
#include "cmpc_sim/scenario_runner.hpp"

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
  app.add_option("--tolerance", tolerance, "largest accepted setpoint difference, m (default 0: bit for bit)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    std::fprintf(stderr, "cmpc-replay: %s\n", e.what());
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
  const std::vector<cmpc::sim::ControllerKind> ids = {cmpc::sil::firmware_controller(hc.sim)};
  try {
    const cmpc::sil::ReplayResult r = cmpc::sil::replay_log(hc, ids[0], log, lockstep);
    std::filesystem::create_directories(out);
    cmpc::sil::write_setpoints_csv(out + "/setpoints.csv", r.replayed);
    if (r.replayed.empty()) {
      std::fprintf(stderr, "cmpc-replay: the controller sent no setpoint over the log's %lld ticks\n",
                   static_cast<long long>(r.ticks));
      return 1;
    }
    if (r.logged.empty()) {
      std::printf("%zu setpoints replayed over %lld ticks; the log has none of its own to compare\n", r.replayed.size(),
                  static_cast<long long>(r.ticks));
      return 0;
    }
    std::printf("%zu setpoints replayed, %zu in the log, %zu compared, %zu unmatched: largest difference %.3g m "
                "(tolerance %.3g m)\n",
                r.replayed.size(), r.logged.size(), r.compared, r.unmatched, r.max_difference, tolerance);
    if (r.unmatched > 0 || r.max_difference > tolerance) {
      std::fprintf(stderr, "cmpc-replay: setpoints differ from the log's (%zu of %zu unmatched, largest difference %.3g m)\n",
                   r.unmatched, r.logged.size(), r.max_difference);
      return 1;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cmpc-replay: %s\n", e.what());
    return 1;
  }
  return 0;
}
