// cmpc-sil: the firmware loop and the plant node in one process, lock-step over the in-memory bus.
// Exit codes: 0 done, 1 the run failed (I/O, unsupported horizon), 2 bad option or config.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "cmpc_sil/host_clock.hpp"
#include "cmpc_sil/sil_run.hpp"
#include "cmpc_sim/scenario_runner.hpp"

namespace {

bool parse_fault(const std::string& s, cmpc::hal::FaultConfig& fc) {
  const std::size_t eq = s.find('=');
  if (eq == std::string::npos) return false;
  const std::string kind = s.substr(0, eq), rate = s.substr(eq + 1);
  char* end = nullptr;
  const unsigned long ppm = std::strtoul(rate.c_str(), &end, 10);
  if (rate.empty() || *end != '\0' || ppm > 1000000) return false;
  for (std::size_t k = 0; k < cmpc::hal::kFaultKindCount; ++k) {
    const auto fk = static_cast<cmpc::hal::FaultKind>(k);
    if (kind == cmpc::hal::to_string(fk)) {
      fc.rate(fk) = static_cast<std::uint32_t>(ppm);
      return true;
    }
  }
  return false;
}

}  // namespace

namespace {

// The loop's start certificate in one line (the bus's start_* pages say the same).
std::string start_line(const cmpc::fw::StartReport& s) {
  char b[160];
  const char* axis = s.axis == 0 ? "x" : "y";
  switch (s.verdict) {
    case cmpc::fw::StartVerdict::Ready: std::snprintf(b, sizeof b, "certified with T_init = %.3g s", s.T_init); break;
    case cmpc::fw::StartVerdict::Wait:
      std::snprintf(b, sizeof b, "certified after a wait of %.3g s (T_init = %.3g s; %s needs the longest)", s.wait_s, s.T_init, axis);
      break;
    case cmpc::fw::StartVerdict::Refused:
      std::snprintf(b, sizeof b, "refused: tick 0 needs a wait of %.3g s on %s (policy refuse, or beyond max_wait)",
                    s.wait_s, axis);
      break;
    case cmpc::fw::StartVerdict::Impossible:
      std::snprintf(b, sizeof b, "impossible: the %s condition fails on %s with any initial double stance (%s)",
                    cmpc::to_string(s.binding), axis, cmpc::to_string(s.reason));
      break;
    default: std::snprintf(b, sizeof b, "not checked"); break;
  }
  return b;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"cmpc-sil: firmware loop + plant node, lock-step over the in-memory CAN bus"};
  std::string config, out, fw_config;
  std::vector<std::string> sets, faults;
  std::uint64_t seed = 1;
  bool no_timing = false, help_config = false, wall = false;
  app.add_option("--config", config, "simulator TOML file (default: the built-in paper config)");
  app.add_option("--set", sets, "section.key=value (also firmware.* and plant.*, see --help-config)");
  app.add_option("--fw-config", fw_config, "the firmware side from this firmware TOML file (e.g. config/robot-nao.toml) "
                                          "instead of the simulator's translated config");
  app.add_option("--out", out, "output directory: <scenario>_<controller>_<axis>.csv and bus.log");
  app.add_option("--fault", faults, "KIND=PPM random fault of the in-memory bus (drop, delay, corrupt, reorder, "
                                    "duplicate, sender_stopped, bus_off), repeatable");
  app.add_option("--fault-seed", seed, "seed of the fault stream");
  app.add_flag("--no-timing", no_timing, "write solve_us as 0");
  app.add_flag("--wall-time", wall, "measure tick compute on steady_clock (default: the thread's CPU time)");
  app.add_flag("--help-config", help_config, "list the firmware.* and plant.* keys");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    std::fprintf(stderr, "cmpc-sil: %s\n", e.what());
    return 2;
  }
  if (help_config) {
    std::cout << cmpc::sil::host_keys_help();
    return 0;
  }
  if (out.empty()) {
    std::fprintf(stderr, "cmpc-sil: --out DIR is required\n");
    return 2;
  }
  cmpc::sil::SilOptions o;
  o.faults.seed = seed;
  o.faults.delay_min_ns = 1000000;
  o.faults.delay_max_ns = 5000000;
  o.faults.stop_ns = 30000000;
  o.faults.bus_off_ns = 20000000;
  o.faults.min_gap_frames = 20;
  for (const std::string& f : faults)
    if (!parse_fault(f, o.faults)) {
      std::fprintf(stderr, "cmpc-sil: --fault %s: expected KIND=PPM with a known kind and 0 <= PPM <= 1000000\n", f.c_str());
      return 2;
    }
  o.timing = !no_timing;
  cmpc::sil::ThreadCpuClock cpu_clock;
  if (!wall) o.timing_clock = &cpu_clock;
  o.out_dir = out;
  cmpc::sil::HostConfig hc;
  try {
    hc = cmpc::sil::load_host_config(config, sets, fw_config);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cmpc-sil: %s\n", e.what());
    return 2;
  }
  try {
    {
      const cmpc::sim::ControllerKind id = cmpc::sil::firmware_controller(hc.sim);
      const cmpc::sil::SilResult r = cmpc::sil::run_sil(hc, id, o);
      std::uint64_t injected = 0;
      for (std::uint64_t n : r.bus.faults) injected += n;
      // Stale events of the inputs the loop uses (the others are never sent to it).
      std::uint64_t corrupted = 0, repeated = 0, wrong_sequence = 0, lost = 0, stale = 0;
      for (std::size_t m = 0; m < cmpc::proto::kMessageCount; ++m) {
        const auto& e = r.fw_e2e[m];
        corrupted += e.corrupted;
        repeated += e.repeated;
        wrong_sequence += e.wrong_sequence;
        lost += e.lost;
        const bool input = m == cmpc::proto::index(cmpc::proto::Message::SupervisorHeartbeat) ||
                           m == cmpc::proto::index(cmpc::proto::Message::RobotStateX) ||
                           m == cmpc::proto::index(cmpc::proto::Message::RobotStateY) ||
                           (m >= cmpc::proto::index(cmpc::proto::Message::SurfaceAccel0) &&
                            m < cmpc::proto::index(cmpc::proto::Message::SurfaceAccel0) + hc.loop.accel_sources);
        if (input) stale += e.stale_events;
      }
      std::printf("%s: %lld ticks; tick compute (%s) median %.1f us, p99 %.1f us, max %.1f us; iteration-cap hits %llu\n",
                  cmpc::sim::to_string(id), static_cast<long long>(r.ticks), wall ? "wall" : "cpu",
                  static_cast<double>(r.compute_median_ns) / 1000.0, static_cast<double>(r.compute_p99_ns) / 1000.0,
                  static_cast<double>(r.compute_max_ns) / 1000.0, static_cast<unsigned long long>(r.iteration_cap_hits));
      for (int node = 1; node >= 0; --node) {
        std::printf("%s: faults injected on %s frames:", cmpc::sim::to_string(id), node == 1 ? "plant" : "firmware");
        for (std::size_t k = 0; k < cmpc::hal::kFaultKindCount; ++k)
          std::printf("%s %s %llu", k ? "," : "", cmpc::hal::to_string(static_cast<cmpc::hal::FaultKind>(k)),
                      static_cast<unsigned long long>(r.faults_by_sender[node][k]));
        std::printf("\n");
      }
      std::printf("%s: detected by the firmware: corrupted %llu, repeated %llu, wrong sequence %llu, lost %llu, "
                  "stale events %llu, "
                  "stale-state ticks %llu, accel-unknown ticks %llu, accel excluded %llu, bus-off ticks %llu, "
                  "overruns %llu, safe-stop entries %llu; by the plant node: rejected %llu (of %llu injected in all)\n",
                  cmpc::sim::to_string(id), static_cast<unsigned long long>(corrupted),
                  static_cast<unsigned long long>(repeated), static_cast<unsigned long long>(wrong_sequence),
                  static_cast<unsigned long long>(lost),
                  static_cast<unsigned long long>(stale), static_cast<unsigned long long>(r.loop.state_stale_ticks),
                  static_cast<unsigned long long>(r.loop.accel_unknown_ticks),
                  static_cast<unsigned long long>(r.fusion[0].excluded_band + r.fusion[0].excluded_e2e +
                                                  r.fusion[0].excluded_stale + r.fusion[0].excluded_range),
                  static_cast<unsigned long long>(r.loop.bus_off_ticks),
                  static_cast<unsigned long long>(r.schedule.overruns),
                  static_cast<unsigned long long>(r.loop.safe_stop_entries),
                  static_cast<unsigned long long>(r.plant.rx_rejected), static_cast<unsigned long long>(injected));
      if (r.start.verdict != cmpc::fw::StartVerdict::NotChecked)
        std::printf("%s start: %s\n", cmpc::sim::to_string(id), start_line(r.start).c_str());
      for (std::size_t k = 0; k < r.runs.size(); ++k) {
        const auto& a = r.runs[k];
        // Nothing ran (a refused start): no tick was feasible either.
        const std::string verdict = r.axis_counters[k].ticks == 0 ? "no controller tick (the walk never started)"
                                    : a.failed ? "first infeasible tick " + std::to_string(a.fail_tick)
                                               : "feasible at every tick";
        std::printf("%s %s: %s\n", cmpc::sim::to_string(id), cmpc::sim::axis_name(a.axis), verdict.c_str());
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cmpc-sil: %s\n", e.what());
    return 1;
  }
  return 0;
}
