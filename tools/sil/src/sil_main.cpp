// cmpc-sil: the firmware loop and the plant node in one process, lock-step over the in-memory bus.
// Exit codes: 0 done (a controller failing is a result), 1 run-time error (a write failed), 2 bad
// option or config (an unsupported horizon, a run beyond the cost limits without --allow-large, a
// non-empty --out without --force), 3 --out in use by another run, 4 the run is not valid: the
// plant's state left what the protocol carries (RobotState frames could not be encoded), 130
// SIGINT/SIGTERM (the run stopped, nothing of it written).
#include <CLI/CLI.hpp>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "cmpc_sil/host_clock.hpp"
#include "cmpc_sil/sil_run.hpp"
#include "cmpc_sim/run_cost.hpp"
#include "cmpc_sim/scenario_runner.hpp"
#include "cmpc_tools/checked_number.hpp"
#include "cmpc_tools/interrupt.hpp"
#include "cmpc_tools/output_dir.hpp"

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

constexpr int kExitInvalidRun = 4;

bool stop_requested() { return cmpc::tools::interrupted(); }

// What the loop did: the states in the order entered (at most the first 12 changes), the ticks in
// each, the safe stops and what the plant could not send.
void print_loop_summary(const char* name, const cmpc::sil::SilResult& r) {
  std::string order;
  for (std::size_t i = 0; i < r.states_entered.size() && i < 12; ++i)
    order += std::string(i ? " > " : "") + cmpc::proto::to_string(r.states_entered[i]);
  if (r.states_entered.size() > 12) order += " > ... (" + std::to_string(r.states_entered.size()) + " in all)";
  std::printf("%s: states entered: %s; ticks", name, order.c_str());
  for (std::size_t s = 0; s < cmpc::proto::kLoopStateCount; ++s)
    std::printf("%s %s %llu", s ? "," : "", cmpc::proto::kLoopStateNames[s], static_cast<unsigned long long>(r.state_ticks[s]));
  std::printf("; safe stops %llu; frames the plant could not encode %llu (robot state %llu)\n",
              static_cast<unsigned long long>(r.loop.safe_stop_entries),
              static_cast<unsigned long long>(r.plant.encode_failures),
              static_cast<unsigned long long>(r.state_encode_failures));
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
  std::string seed_text = "1";
  bool no_timing = false, help_config = false, wall = false, force = false, allow_large = false;
  app.add_option("--config", config, "simulator TOML file (default: the built-in paper config)");
  app.add_option("--set", sets, "section.key=value (also firmware.* and plant.*, see --help-config)");
  app.add_option("--fw-config", fw_config, "the firmware side from this firmware TOML file (e.g. config/robot-nao.toml) "
                                          "instead of the simulator's translated config");
  app.add_option("--out", out, "output directory: <scenario>_<controller>_<axis>.csv and bus.log");
  app.add_option("--fault", faults, "KIND=PPM random fault of the in-memory bus (drop, delay, corrupt, reorder, "
                                    "duplicate, sender_stopped, bus_off), repeatable");
  app.add_option("--fault-seed", seed_text, "seed of the fault stream (0 .. 2^64-1)");
  app.add_flag("--force", force, "replace a previous run's files in --out (else a non-empty --out is refused)");
  app.add_flag("--allow-large", allow_large, "run even when the estimated cost is beyond the limits (as cmpc-sim)");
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
  try {
    seed = cmpc::tools::parse_u64("--fault-seed", seed_text);
  } catch (const cmpc::tools::NumberError& e) {
    std::fprintf(stderr, "cmpc-sil: %s\n", e.what());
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
  o.keep_reports = false;  // the summary needs the counters only: per tick, the two CSV rows are kept
  cmpc::sil::ThreadCpuClock cpu_clock;
  if (!wall) o.timing_clock = &cpu_clock;
  o.out_dir = out;
  cmpc::sil::HostConfig hc;
  try {
    hc = cmpc::sil::load_host_config(config, sets, fw_config);
    // One controller on two axes: cmpc-sim run's estimate of its time and memory, refused beyond
    // the same limits (run.duration / gait.steps / horizon.T_c named).
    cmpc::sim::SimConfig one = hc.sim;  // the firmware runs one controller ("both" means C1)
    if (one.controller == cmpc::sim::ControllerChoice::Both) one.controller = cmpc::sim::ControllerChoice::C1;
    cmpc::sim::check_cost(cmpc::sim::estimate_cost(one, cmpc::sim::Command::Run, 1), allow_large);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cmpc-sil: %s\n", e.what());
    return 2;
  }
  cmpc::tools::install_interrupt_handlers(cmpc::tools::InterruptMode::Poll);
  o.stop = stop_requested;
  try {
    cmpc::tools::OutputDirClaim claim(out, force, {"*.csv", "bus.log"});
    {
      const cmpc::sim::ControllerKind id = cmpc::sil::firmware_controller(hc.sim);
      const cmpc::sil::SilResult r = cmpc::sil::run_sil(hc, id, o);
      for (const std::string& f : r.files) claim.record(f);
      claim.write_manifest();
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
      print_loop_summary(cmpc::sim::to_string(id), r);
      if (hc.has_planner())
        std::printf("%s %s\n", cmpc::sim::to_string(id), cmpc::sil::planner_summary(r.plans, r.planner).c_str());
      if (r.state_encode_failures > 0) {
        // Past the protocol's range the loop no longer sees the plant: no verdict on the controller.
        std::fprintf(stderr,
                     "cmpc-sil: the run is not valid: the plant's state left what RobotState carries (ComPosition "
                     "+-%g m, ComVelocity +-%g m/s) at t = %.2f s; %llu state frames not sent (see gait.steps, "
                     "run.duration)\n",
                     cmpc::proto::signal(cmpc::proto::Message::RobotStateX, 0).max(),
                     cmpc::proto::signal(cmpc::proto::Message::RobotStateX, 1).max(),
                     static_cast<double>(r.first_state_failure_k) * hc.sim.dt(),
                     static_cast<unsigned long long>(r.state_encode_failures));
        return kExitInvalidRun;
      }
      const bool always_running = r.state_ticks[static_cast<std::size_t>(cmpc::proto::LoopState::Running)] ==
                                  static_cast<std::uint64_t>(r.ticks);
      if (r.start.verdict != cmpc::fw::StartVerdict::NotChecked)
        std::printf("%s start: %s\n", cmpc::sim::to_string(id), start_line(r.start).c_str());
      for (std::size_t k = 0; k < r.runs.size(); ++k) {
        const auto& a = r.runs[k];
        // Nothing ran (a refused start): no tick was feasible either; a run that left the running
        // state is feasible only where the controller ran, and says how long that was.
        const std::string verdict =
            r.axis_counters[k].ticks == 0 ? "no controller tick (the walk never started)"
            : a.failed                    ? "first infeasible tick " + std::to_string(a.fail_tick)
            : always_running              ? std::string("feasible at every tick")
                                          : "feasible at every tick the controller ran (running " +
                                   std::to_string(r.state_ticks[2]) + " of " + std::to_string(r.ticks) + " ticks)";
        std::printf("%s %s: %s\n", cmpc::sim::to_string(id), cmpc::sim::axis_name(a.axis), verdict.c_str());
      }
    }
  } catch (const cmpc::sil::SilInterrupted&) {
    std::fprintf(stderr, "cmpc-sil: interrupted (signal %d): the run stopped, nothing of it written\n",
                 cmpc::tools::interrupt_signal());
    return cmpc::tools::kExitInterrupted;
  } catch (const cmpc::tools::OutputDirError& e) {
    std::fprintf(stderr, "cmpc-sil: %s\n", e.what());
    return e.kind() == cmpc::tools::OutputDirError::Kind::Busy ? 3 : e.kind() == cmpc::tools::OutputDirError::Kind::NotEmpty ? 2 : 1;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "cmpc-sil: out of memory (lower run.duration or gait.steps)\n");
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cmpc-sil: %s\n", e.what());
    return 1;
  }
  return 0;
}
