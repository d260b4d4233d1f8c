// Software in the loop: the firmware loop (firmware/, unchanged) and the plant node in one
// process, in lock-step over the in-memory bus with a FakeClock: tick k publishes the plant at
// t_k (with the supervisor's heartbeat first: the enable handshake completes at tick 0, when the
// first state, accelerometers and heartbeat arrive together), runs one firmware tick, applies
// the setpoint and integrates to t_{k+1}. No sleeping; the
// tick compute time is measured on a real clock.
#pragma once
#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "cmpc_fw/control_loop.hpp"
#include "cmpc_hal/memory_bus.hpp"
#include "cmpc_sil/host_config.hpp"
#include "cmpc_sil/plant_node.hpp"
#include "cmpc_sim/closed_loop.hpp"
#include "cmpc_tools/planner_node.hpp"

namespace cmpc::sil {

// A scripted event at the start of tick k (before the plant publishes).
struct SilEvent {
  // Heartbeat: the supervisor's heartbeat off (param 0) or on (1); EnableRequest: its enable
  // request withdrawn (0) or set (1); RestartSupervisor: its alive counters start again at param;
  // Accelerometers: the plant's accelerometer frames off (0) or on (1); Planner: the planner node
  // silent (0: neither heartbeat nor plans) or polled again (1).
  enum class Kind { StopPlant, BusOff, Supervisor, InjectPlant, StallFirmware, Heartbeat, EnableRequest,
                    RestartSupervisor, Accelerometers, Planner };
  std::int64_t k = 0;
  Kind kind = Kind::StopPlant;
  std::int64_t param = 0;  // ns for StopPlant / BusOff / StallFirmware (the tick's extra duration);
                           // fault param for InjectPlant; see above for the supervisor's kinds
  proto::SupervisorCommand command = proto::SupervisorCommand::ResetFaults;
  hal::FaultKind fault = hal::FaultKind::Drop;
};

struct SilOptions {
  hal::FaultConfig faults{};      // random faults of the in-memory bus (rates 0: none)
  std::vector<SilEvent> events;
  bool timing = true;             // false: solve_us 0 in the CSVs (byte-identical reruns)
  std::string out_dir;            // empty: nothing written
  bool keep_reports = true;
  const hal::MonotonicClock* timing_clock = nullptr;  // measures tick compute; null: steady_clock
  bool (*stop)() = nullptr;       // asked before every tick; true: the run ends with SilInterrupted
};

// Thrown by run_sil when SilOptions::stop said so: nothing of the run was written.
struct SilInterrupted : std::runtime_error {
  SilInterrupted() : std::runtime_error("interrupted") {}
};

// What the plant node received in one tick: a setpoint frame (got), as decoded.
struct ReceivedSetpoint {
  bool got = false;
  proto::ZmpSetpointMsg setpoint{};
};

// One tick of a planner run (HostConfig::has_planner), as plan_ticks.csv has it: what the planner
// was told, the region of the plan the controller walked at that tick (its footstep queue's,
// loop.queue().region at the tick's plan time) and the feet on the ground then.
struct PlanTick {
  std::int64_t k = 0;
  double t = 0.0;          // s, run time (k dt)
  double plan_t = 0.0;     // s, the plan clock (the gait clock: 0 at the first walking tick)
  proto::LoopState state = proto::LoopState::WaitingForState;
  bool ran[2] = {false, false};   // the axis controllers ran this tick
  double zmp[2] = {0.0, 0.0};     // the ZMP the loop commanded (after the slew limit), m
  double applied[2] = {0.0, 0.0}; // the ZMP the plant applied (the setpoint frame, 1 um quanta), m
  double com[2] = {0.0, 0.0}, com_vel[2] = {0.0, 0.0};  // measured at t_k
  double region_lo[2] = {0.0, 0.0}, region_hi[2] = {0.0, 0.0};  // the active region, m
  double left[2] = {0.0, 0.0}, right[2] = {0.0, 0.0};  // the feet's latest landed centres, m
  char stance = 'B';       // 'L' / 'R': single stance on that foot; 'B' both feet down
  int queued = 0;          // steps in the controller's queue
  proto::PlanStatusMsg status{};  // the PlanStatus the loop sent this tick
};

struct SilResult {
  sim::ControllerKind controller = sim::ControllerKind::Contingency;
  std::vector<sim::AxisRunResult> runs;  // x, y
  std::vector<fw::TickReport> reports;
  std::vector<ReceivedSetpoint> received;  // per tick, with reports
  fw::LoopCounters loop{};
  fw::StartReport start{};  // the start certificate the loop's configure() computed
  fw::FusionCounters fusion[2]{};
  fw::ScheduleCounters schedule{};
  cmpc::AxisCounters axis_counters[2]{};
  PlantCounters plant{};
  std::uint64_t state_encode_failures = 0;  // RobotState frames the plant could not encode
  std::int64_t first_state_failure_k = -1;  // the plant's first period its state left RobotState's range
  hal::MemoryBusStats bus{};
  hal::CanBusStats fw_bus{}, plant_bus{};
  std::array<proto::E2eCounters, proto::kMessageCount> fw_e2e{};
  std::uint64_t faults_logged = 0;
  // Injected faults by sender (0 firmware, 1 plant node) and FaultKind, from the bus's fault log.
  std::uint64_t faults_by_sender[2][hal::kFaultKindCount] = {};
  std::uint16_t flags_seen = 0;  // OR over every tick
  // Ticks spent in each loop state (proto::LoopState), and the order the states were entered in.
  std::uint64_t state_ticks[proto::kLoopStateCount] = {};
  std::vector<proto::LoopState> states_entered;
  std::int64_t ticks = 0;
  std::int64_t compute_median_ns = 0, compute_p99_ns = 0, compute_max_ns = 0;
  std::uint64_t iteration_cap_hits = 0;
  std::vector<std::string> files;
  // Planner runs: every plan the planner node sent (with its answer; answer_tick the controller's
  // tick that answered it) and every tick.
  std::vector<tools::SentPlan> plans;
  std::vector<PlanTick> plan_ticks;
  tools::PlannerCounters planner{};
};

// Runs one controller (C1 or C2) on both axes. With a planner scenario (c.has_planner()) the
// planner node sends the gait over the bus (a fourth node), polled before the plant's burst each
// tick, and out_dir gets plan.csv, plan_steps.csv and plan_ticks.csv too. Throws std::runtime_error on an unsupported
// horizon or a configuration the loop refuses.
SilResult run_sil(const HostConfig& c, sim::ControllerKind id, const SilOptions& o);

// Writes <scenario>_<controller>_<axis>.csv (cmpc-sim run's trace format) of the scenario's moving
// axes into dir, appending their names to `files`. Shared with cmpc-physics.
void write_axis_traces(const std::string& dir, const sim::SimConfig& c, sim::ControllerKind id,
                       const std::vector<sim::AxisRunResult>& runs, std::vector<std::string>& files);

// plan.csv (a row per plan sent) and plan_steps.csv (a row per step of each plan) of a planner run
// into dir, and plan_ticks.csv (a row per tick) when `ticks` is given (cmpc-sil; cmpc-plant does not
// see the controller's queue), appending their names to `files`.
// One line: plans sent, their answers by name, heartbeats, unanswered.
std::string planner_summary(const std::vector<tools::SentPlan>& plans, const tools::PlannerCounters& c);

void write_plan_outputs(const std::string& dir, const std::vector<tools::SentPlan>& plans,
                        const std::vector<PlanTick>* ticks, std::vector<std::string>& files);

}  // namespace cmpc::sil
