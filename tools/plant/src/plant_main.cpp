// cmpc-plant --can IFACE --config FILE [--set ...] --out DIR [--duration S]
// The plant node on SocketCAN: the simulator's plant and scenario in real time (CLOCK_MONOTONIC
// absolute periods). Each period it publishes the robot state and the accelerometers (plant.*
// keys: several, noise, bias, dropouts), then takes the latest setpoint at the period's end and
// integrates with it. Writes <scenario>_<controller>_<axis>.csv as cmpc-sim run does: zmp as
// applied, com, com_vel, dcm and surface_acc true; feasible / fallback / outcome / iterations /
// solve_us from the controller's latest status frame (iterations are the larger axis's, solve_us
// the firmware's whole previous tick; feasible only in a state whose controllers tick, Running or
// Finishing); the columns only the controller knows are 0.
// --lockstep (with cmpc-fw-lockstep): waits for the firmware's first status frame before tick 0
// (the start handshake), sends each period's accelerometers before its robot state, and steps only
// once the firmware's status for that period arrived (or --lockstep-timeout-ms passed, counted
// as a period without a setpoint); periods start on absolute 100 Hz deadlines, late ones at once.
// Then both processes count the same ticks whatever a tick costs (emulation, a loaded host).
// --out DIR is claimed before the bus is opened (tools/common output_dir.hpp, as cmpc-sil): locked
// for the run, a non-empty DIR refused without --force, with --force the previous run's files
// (its manifest, every top-level .csv) removed first; the CSVs are listed in DIR/.cmpc-files.
// A planner scenario (planner.* keys, [planner]): the planner node on a second socket of the same
// interface sends the gait as footstep plans before each period's burst and reads PlanStatus; the
// firmware must run with gait.source = planner (cmpc-fw --set gait.source=planner; host_loop.sh
// --fw-set gait.source=planner). --out gets plan.csv and plan_steps.csv too. With --lockstep the
// node runs on the nominal time k dt and, each period, reads the controller's PlanStatus of the
// tick before (waited for, as the status; the handshake tick's dropped), so its plans and their
// answers equal cmpc-sil's (plan.csv's answer_tick: the controller's tick that answered, as
// cmpc-sil's; free-running: the period that read the answer). No PlanStatus after the handshake:
// exit 1 (the firmware's gait is not a planner's).
// Exit codes: 0 done, 1 I/O error or (lock-step) no firmware answered, 2 bad option or config (a
// non-empty --out without --force), 3 CAN interface missing or unusable, or --out in use by another
// run, 4 the run is not valid: the plant's state left what RobotState carries (its frames could not
// be encoded). SIGINT/SIGTERM end the run: the CSVs of the periods run (each complete, renamed into
// place), then the manifest.
#include <poll.h>

#include <CLI/CLI.hpp>

#include <csignal>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "cmpc_fw/control_loop.hpp"
#include "cmpc_hal/linux_clock.hpp"
#include "cmpc_hal/socketcan_bus.hpp"
#include "cmpc_sil/host_config.hpp"
#include "cmpc_sil/lockstep_socketcan.hpp"
#include "cmpc_sil/plant_node.hpp"
#include "cmpc_sil/sil_run.hpp"
#include "cmpc_sim/run_cost.hpp"
#include "cmpc_sim/scenario_runner.hpp"
#include "cmpc_tools/cli.hpp"
#include "cmpc_tools/output_dir.hpp"

namespace {
volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

// Lock-step: drains the bus until a status frame more than `statuses` has come, or the deadline
// passes. True when one came; *got tells whether a setpoint came with it.
bool wait_status(cmpc::sil::PlantNode& plant, int fd, const cmpc::hal::LinuxMonotonicClock& clock,
                 std::uint64_t statuses, std::int64_t deadline_ns, bool* got) {
  for (;;) {
    if (plant.receive_pending(clock.now_ns())) *got = true;
    if (plant.counters().statuses > statuses) return true;
    const std::int64_t left = deadline_ns - clock.now_ns();
    if (left <= 0 || g_stop) return false;
    pollfd p{fd, POLLIN, 0};
    (void)poll(&p, 1, static_cast<int>(left / 1000000 + 1));
  }
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"cmpc-plant: the simulator's plant and scenario as a CAN node"};
  std::string iface, config, out;
  std::vector<std::string> sets;
  double duration = 0.0;
  bool lockstep = false, force = false;
  int lockstep_timeout_ms = 2000;
  app.add_option("--can", iface, "CAN interface, e.g. vcan0")->required();
  app.add_option("--config", config, "simulator TOML file")->required();
  app.add_option("--set", sets, "section.key=value (also plant.*), repeatable");
  app.add_option("--out", out, "output directory")->required();
  app.add_flag("--force", force, "replace a previous run's files in --out (else a non-empty --out is refused)");
  app.add_option("--duration", duration, "seconds (default: the scenario's run duration)");
  app.add_flag("--lockstep", lockstep, "step on the firmware's status frames (with cmpc-fw-lockstep)");
  app.add_option("--lockstep-timeout-ms", lockstep_timeout_ms, "lock-step: longest wait for a status frame, ms")
      ->check(CLI::Range(1, 60000));
  if (const int rc = cmpc::tools::parse_or_exit(app, argc, argv, "cmpc-plant: "); rc >= 0) return rc;
  cmpc::sil::HostConfig hc;
  if (const int rc = cmpc::tools::load_or_exit(hc, [&] { return cmpc::sil::load_host_config(config, sets); }, "cmpc-plant");
      rc >= 0)
    return rc;
  const std::vector<cmpc::sim::ControllerKind> ids = {cmpc::sil::firmware_controller(hc.sim)};
  // The periods it will record, bounded before the bus is opened: every period keeps a row per
  // axis until the CSVs are written (cmpc-sim's memory limit).
  const double run_s = duration > 0.0 ? duration : hc.sim.run_duration();
  const double max_s = cmpc::sim::kMaxEstimatedBytes / (2.0 * sizeof(cmpc::sim::TickRecord)) * hc.sim.dt();
  if (!(duration >= 0.0 && run_s <= max_s)) {
    std::fprintf(stderr, "cmpc-plant: --duration: must be a number of seconds in [0, %.0f] (the rows kept until the "
                 "CSVs are written)\n", max_s);
    return 2;
  }
  // The output directory, claimed before the bus is opened: a busy or non-empty --out is refused
  // before a frame is sent, and the lock is held until the CSVs and the manifest are written.
  std::unique_ptr<cmpc::tools::OutputDirClaim> claim;
  try {
    claim = std::make_unique<cmpc::tools::OutputDirClaim>(out, force, std::vector<std::string>{"*.csv"});
  } catch (const cmpc::tools::OutputDirError& e) {
    std::fprintf(stderr, "cmpc-plant: %s\n", e.what());
    using Kind = cmpc::tools::OutputDirError::Kind;
    return e.kind() == Kind::Busy ? 3 : e.kind() == Kind::NotEmpty ? 2 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cmpc-plant: %s: %s\n", out.c_str(), e.what());
    return 1;
  }
  cmpc::hal::SocketCanOpenResult opened = cmpc::hal::SocketCanBus::open(iface.c_str());
  if (!opened.ok()) {
    char line[160];
    std::fprintf(stderr, "cmpc-plant: %s\n", cmpc::hal::describe(opened, line, sizeof line));
    return 3;
  }
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);

  cmpc::sil::PlantNode plant(hc, opened.bus);
  // The planner on its own socket: the plant's socket does not receive its own frames.
  cmpc::hal::SocketCanOpenResult planner_bus;
  std::unique_ptr<cmpc::sil::LockstepPlannerBus> planner_lockstep;  // lock-step: the node's socket on nominal time
  std::unique_ptr<cmpc::tools::PlannerNode> planner;
  if (hc.has_planner()) {
    planner_bus = cmpc::hal::SocketCanBus::open(iface.c_str());
    if (!planner_bus.ok()) {
      char line[160];
      std::fprintf(stderr, "cmpc-plant: planner: %s\n", cmpc::hal::describe(planner_bus, line, sizeof line));
      return 3;
    }
    cmpc::hal::CanBus* node_bus = &planner_bus.bus;
    if (lockstep) {
      planner_lockstep = std::make_unique<cmpc::sil::LockstepPlannerBus>(planner_bus.bus, hc.loop.protocol);
      node_bus = planner_lockstep.get();
    }
    planner = std::make_unique<cmpc::tools::PlannerNode>(hc.loop.protocol, *node_bus, hc.planner);
  }
  cmpc::hal::LinuxMonotonicClock clock;
  const double dt = hc.sim.dt();
  const auto period = static_cast<std::int64_t>(std::llround(dt * 1e9));
  const auto ticks = static_cast<std::int64_t>(std::llround((duration > 0.0 ? duration : hc.sim.run_duration()) / dt));
  std::vector<cmpc::sim::AxisRunResult> runs(2);
  for (int a = 0; a < 2; ++a) {
    runs[static_cast<std::size_t>(a)].controller = ids[0];
    runs[static_cast<std::size_t>(a)].axis = a == 0 ? cmpc::Axis::X : cmpc::Axis::Y;
  }
  const double omega = std::sqrt(hc.sim.g / hc.sim.l);
  const int fd = opened.bus.native_handle();
  const std::int64_t timeout_ns = static_cast<std::int64_t>(lockstep_timeout_ms) * 1000000;
  std::uint64_t status_timeouts = 0, plan_status_timeouts = 0;
  if (lockstep) {
    // The start handshake: the firmware is listening once its first (waiting) status is on the bus.
    bool got = false;
    if (!wait_status(plant, fd, clock, plant.counters().statuses, clock.now_ns() + 30 * timeout_ns, &got)) {
      std::fprintf(stderr, "cmpc-plant: --lockstep: no status frame from the firmware on %s within %d ms\n",
                   iface.c_str(), 30 * lockstep_timeout_ms);
      return 1;
    }
    // The handshake's tick is the harness's, not one of the run's (cmpc-sil has none): its
    // PlanStatus is read and dropped. None at all: the firmware's gait is not a planner's.
    if (planner_lockstep) {
      if (!planner_lockstep->wait_plan_status(clock, clock.now_ns() + timeout_ns, 0, [] { return g_stop != 0; })) {
        std::fprintf(stderr, "cmpc-plant: --lockstep: planner.scenario is set but the firmware on %s sent no PlanStatus "
                     "within %d ms of its first status (run it with gait.source = planner)\n", iface.c_str(),
                     lockstep_timeout_ms);
        return 1;
      }
      planner_lockstep->discard();
    }
  }
  const std::int64_t t0 = clock.now_ns();
  std::int64_t late_ns = 0;  // lock-step: how far the periods have slipped behind t0 + k dt
  std::int64_t k = 0;
  for (; k < ticks && !g_stop; ++k) {
    const std::int64_t release = t0 + late_ns + k * period;
    while (!clock.sleep_until(release) && !g_stop) {
    }
    if (lockstep && clock.now_ns() - release > 0) late_ns += clock.now_ns() - release;
    const double t = static_cast<double>(k) * dt;
    cmpc::sim::PlantState measured[2] = {plant.state(0), plant.state(1)};
    const std::uint64_t statuses = plant.counters().statuses;
    // Before the burst: its frames reach this period. In lock-step on the nominal time k dt (the
    // plan clock, heartbeats and answer timeouts as in cmpc-sil, however long a period took).
    if (planner) planner->poll(k, lockstep ? k * period : clock.now_ns());
    plant.publish(k, lockstep);
    if (lockstep) {
      bool got = false;
      const bool status = wait_status(plant, fd, clock, statuses, clock.now_ns() + timeout_ns, &got);
      if (!status && !g_stop) ++status_timeouts;
      // The tick's PlanStatus (sent after its status) before the next poll reads the answers.
      if (status && planner_lockstep &&
          !planner_lockstep->wait_plan_status(clock, clock.now_ns() + timeout_ns, k * period, [] { return g_stop != 0; }) &&
          !g_stop)
        ++plan_status_timeouts;
      plant.end_period(got);
    } else {
      while (!clock.sleep_until(t0 + (k + 1) * period - period / 10) && !g_stop) {
      }
      plant.consume(clock.now_ns());
    }
    for (int a = 0; a < 2; ++a) {
      cmpc::sim::TickRecord r;
      r.t = t;
      r.zmp = plant.applied_zmp(a);
      r.com = measured[a].com;
      r.com_vel = measured[a].com_vel;
      r.dcm = measured[a].com + measured[a].com_vel / omega;
      r.surface_acc = plant.surface_acc(a, t);
      // What the status frame tells: fallback per axis, centre held for either. The controllers
      // tick only in Running and Finishing; in another state (Standing's balance law, Holding,
      // ...) no QP ran, and the tick is written as cmpc-sil writes one (not feasible, centre held).
      const std::uint16_t fl = plant.has_status() ? plant.status().fault_flags : 0;
      const cmpc::proto::LoopState st = plant.status().state;
      const bool mpc = plant.has_status() && (st == cmpc::proto::LoopState::Running || st == cmpc::proto::LoopState::Finishing);
      r.fallback = !plant.has_status() || (fl & cmpc::fw::fallback_flag(a)) != 0 ||
                   st == cmpc::proto::LoopState::SafeStop;
      r.feasible = !r.fallback && mpc;
      r.closed_form_feasible = r.feasible;
      r.outcome = (fl & cmpc::fw::kFaultCentreHeld) || (!mpc && !r.fallback) ? cmpc::TickOutcome::CentreHeld
                  : r.fallback                                             ? cmpc::TickOutcome::InfeasibleFallback
                                                                           : cmpc::TickOutcome::HardSolved;
      r.iterations = plant.has_status() ? static_cast<int>(plant.status().iterations) : 0;
      r.solve_us = plant.has_status() ? static_cast<double>(plant.status().tick_time_us) : 0.0;
      runs[static_cast<std::size_t>(a)].ticks.push_back(r);
    }
    plant.advance(k);
  }
  try {
    for (cmpc::Axis axis : cmpc::sim::moving_axes(hc.sim)) {
      const std::string name = std::string(cmpc::sim::to_string(hc.sim.scenario.kind)) + "_" +
                               cmpc::sim::to_string(ids[0]) + "_" + cmpc::sim::axis_name(axis) + ".csv";
      cmpc::sim::write_trace_csv(claim->path(name), runs[axis == cmpc::Axis::X ? 0 : 1]);
      claim->record(name);
    }
    if (planner) {
      // answer_tick as cmpc-sil's: the controller's tick that answered. In lock-step the node
      // reads tick j's PlanStatus at period j + 1 (waited for above), so that tick is the period
      // that read it less one; free-running the two clocks are not aligned and it stays the
      // period that read the answer.
      std::vector<cmpc::tools::SentPlan> plans = planner->plans();
      if (lockstep)
        for (cmpc::tools::SentPlan& p : plans)
          if (p.answer != cmpc::tools::kNoAnswer) --p.answer_tick;
      std::vector<std::string> files;
      cmpc::sil::write_plan_outputs(out, plans, nullptr, files);
      for (const std::string& f : files) claim->record(f);
    }
    claim->write_manifest();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cmpc-plant: %s\n", e.what());
    return 1;
  }
  const auto& c = plant.counters();
  std::printf("cmpc-plant: %lld periods%s, frames sent %llu (send failures %llu), setpoints %llu, periods without one "
              "%llu, rejected %llu, status timeouts %llu, wall %.3f s for %.3f s of scenario\n",
              static_cast<long long>(k), lockstep ? " (lock-step)" : "", static_cast<unsigned long long>(c.frames_sent),
              static_cast<unsigned long long>(c.send_failures), static_cast<unsigned long long>(c.setpoints),
              static_cast<unsigned long long>(c.periods_without_setpoint), static_cast<unsigned long long>(c.rx_rejected),
              static_cast<unsigned long long>(status_timeouts), static_cast<double>(clock.now_ns() - t0) * 1e-9,
              static_cast<double>(k) * dt);
  if (planner)
    std::printf("cmpc-plant %s%s\n", cmpc::sil::planner_summary(planner->plans(), planner->counters()).c_str(),
                lockstep ? (", PlanStatus timeouts " + std::to_string(plan_status_timeouts)).c_str() : "");
  if (plant.state_encode_failures() > 0) {
    // Past RobotState's range the firmware no longer sees the plant: the run is not valid.
    std::fprintf(stderr, "cmpc-plant: the run is not valid: the plant's state left what RobotState carries at t = %.2f s "
                 "(%llu state frames not sent)\n", static_cast<double>(plant.first_state_failure_k()) * dt,
                 static_cast<unsigned long long>(plant.state_encode_failures()));
    return 4;
  }
  return 0;
}
