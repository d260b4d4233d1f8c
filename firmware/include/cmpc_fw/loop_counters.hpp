// The loop's monotonic counters and the report of its last tick.
#pragma once
#include <cstdint>

#include "cmpc/axis_controller.hpp"
#include "cmpc_hal/fault_flags.hpp"

namespace cmpc::fw {

struct LoopCounters {
  std::uint64_t ticks = 0;
  std::uint64_t frames_received = 0;
  std::uint64_t frames_usable = 0;
  std::uint64_t frames_not_ours = 0;    // the table's messages to other nodes (no filters on the bus)
  std::uint64_t frames_rejected = 0;    // decode or E2E failed (corrupted, repeated, unknown, ...)
  std::uint64_t receive_errors = 0;
  std::uint64_t state_stale_ticks = 0;  // ticks with a robot state older than state_max_age_ns
  std::uint64_t accel_unknown_ticks = 0;  // axis-ticks with no fresh acceleration
  std::uint64_t non_finite_ticks = 0;
  std::uint64_t fallback_ticks = 0;     // axis-ticks with a fallback outcome
  std::uint64_t centre_hold_ticks = 0;
  std::uint64_t safe_stop_entries = 0;
  std::uint64_t safe_stop_ticks = 0;
  std::uint64_t holding_ticks = 0;
  std::uint64_t disabled_ticks = 0;
  std::uint64_t heartbeat_stale_ticks = 0;
  std::uint64_t slewing_ticks = 0;      // ticks whose setpoint was rate-limited
  std::uint64_t bound_violations = 0;   // axis-ticks with a fused acceleration outside [a_min, a_max]
                                        // by more than the AccelX/AccelY resolution
  std::uint64_t setpoints_sent = 0;
  std::uint64_t status_sent = 0;
  std::uint64_t counters_sent = 0;
  std::uint64_t diagnostics_sent = 0;
  std::uint64_t send_failures = 0;
  std::uint64_t encode_failures = 0;
  std::uint64_t bus_off_ticks = 0;
  std::uint64_t recovery_attempts = 0;
  std::uint64_t recoveries = 0;
  std::uint64_t supervisor_commands = 0;
  std::uint64_t heartbeats = 0;
  std::uint64_t resets = 0;             // ResetFaults that left a safe stop
  // Gait from a planner (LoopSettings::gait_source = Planner):
  std::uint64_t planner_heartbeats = 0;
  std::uint64_t plans_accepted = 0;
  std::uint64_t plans_refused = 0;      // answered with a reason (PlanStatus.Answer != 0)
  std::uint64_t plan_status_sent = 0;
  std::uint64_t finishing_ticks = 0;    // ticks walking the queue with the planner silent
};

// What the last tick did.
struct TickReport {
  std::int64_t k = 0;           // the controllers' tick: the gait clock (0 at the first running tick)
  std::int64_t release_ns = 0;
  std::int64_t compute_ns = 0;  // on the timing clock: drain, decode, fuse, both axes, encode, send
  double zmp[2] = {0.0, 0.0};   // commanded (sent when setpoint_sent), after the slew limit
  double target[2] = {0.0, 0.0};  // what the state asked for, before the slew limit
  bool ran[2] = {false, false};  // the controller ticked this axis
  TickOutcome outcome[2] = {TickOutcome::HardSolved, TickOutcome::HardSolved};
  AxisMeasurement<double> measurement[2]{};
  std::uint8_t sources_used[2] = {0, 0};
  std::uint16_t flags = 0;      // proto::FaultFlag bits
  std::uint8_t latched = 0;     // proto::LatchedCause bits
  std::uint16_t events = 0;     // the state machine's inputs (LoopEvent bits)
  proto::LoopState state = proto::LoopState::WaitingForState;
  bool setpoint_sent = false;
};

}  // namespace cmpc::fw
