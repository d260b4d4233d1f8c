// The controller's state and faults as the wire carries them (ControllerStatus's State, FaultFlags
// and Latched signals): the values and their names, which the protocol table hands to the DBC as
// value tables. The firmware's state machine (firmware/include/cmpc_fw/loop_state.hpp) decides
// them; a supervisor, the robot or cmpc-can reads them by these names.
// Fixed size, no heap, no OS: the firmware and the bare-metal image include it.
#pragma once
#include <cstdint>

namespace cmpc::proto {

// The loop's state (ControllerStatus.State, 4 bits). See loop_state.hpp for the transition table.
enum class LoopState : std::uint8_t {
  WaitingForState = 0,  // a robot state or the accelerometers are not fresh: no setpoint
  Standby = 1,          // inputs fresh, armed, no enable requested (or a latched fault): no setpoint
  Running = 2,          // the controller's setpoints
  Holding = 3,          // robot state stale: the last setpoint held, ZmpSetpoint.Hold set
  SafeStop = 4,         // a latched fault: gait frozen, ZMP slewed to the support's centre, until reset
  Disabled = 5,         // the supervisor's Disable: no setpoint until it withdraws and renews the enable
  // With the gait from a planner (issue 18), Running walks the plan's steps, and:
  Standing = 6,         // no step queued: the controller keeps the ZMP in the two feet's support
  Finishing = 7,        // the planner is silent: the queued steps are walked, then standing, no further
};
constexpr std::uint8_t kLoopStateCount = 8;

// Names, indexed by value: the DBC's value table and cmpc-can's decoder print them.
inline constexpr const char* kLoopStateNames[kLoopStateCount] = {
    "waiting_for_state", "standby", "running", "holding", "safe_stop", "disabled", "standing", "finishing"};
constexpr const char* to_string(LoopState s) {
  return static_cast<std::uint8_t>(s) < kLoopStateCount ? kLoopStateNames[static_cast<std::uint8_t>(s)] : "unknown";
}

// Conditions of one tick (ControllerStatus.FaultFlags, 16 bits): set on the tick they hold.
enum FaultFlag : std::uint16_t {
  kFaultAccelUnknown = 1u << 0,    // an axis had no fresh acceleration: full-bounds envelope
  kFaultAccelExcluded = 1u << 1,   // a source was excluded this tick (stale, E2E, range, band)
  kFaultStateStale = 1u << 2,      // a robot state older than its maximum age
  kFaultHeartbeatStale = 1u << 3,  // no supervisor heartbeat within its timeout
  kFaultFallbackX = 1u << 4,       // the x axis used the formulation's fallback
  kFaultFallbackY = 1u << 5,       // the y axis used the formulation's fallback
  kFaultOverrun = 1u << 6,         // the previous tick overran or periods were missed
  kFaultBusOff = 1u << 7,          // bus off or down: recovery attempted
  kFaultSendFailed = 1u << 8,      // a frame could not be sent this tick
  kFaultRxRejected = 1u << 9,      // frames failed decode / E2E this tick
  kFaultSlewing = 1u << 10,        // the setpoint is rate-limited towards its target
  kFaultPlannerStale = 1u << 11,   // gait from a planner: no planner heartbeat within its timeout
  kFaultEncodeFailed = 1u << 12,   // a value outside the protocol's range: the frame was not sent
  kFaultNonFinite = 1u << 13,      // core refused a measurement: last setpoint held
  kFaultCentreHeld = 1u << 14,     // an axis's fallback failed too: box centre held
  kFaultPlanRefused = 1u << 15,    // a footstep plan was refused this tick (PlanStatus.Answer says why)
};
constexpr std::uint16_t kFaultFallback = kFaultFallbackX | kFaultFallbackY;
constexpr std::uint16_t fallback_flag(int axis) { return axis == 0 ? kFaultFallbackX : kFaultFallbackY; }

// Why the loop is in SafeStop (ControllerStatus.Latched, 4 bits): set on entry, cleared only by a
// supervisor ResetFaults that the state machine accepts.
enum LatchedCause : std::uint8_t {
  kLatchedStateLost = 1u << 0,      // robot state stale longer than safe_after_stale_ns
  kLatchedOverruns = 1u << 1,       // overrun_limit deadline overruns in a row
  kLatchedHeartbeatLost = 1u << 2,  // the supervisor's heartbeat timed out while walking
  kLatchedEnableDropped = 1u << 3,  // the supervisor withdrew its enable while walking
};

// Names, indexed by bit (nullptr: unused): the DBC's value tables and cmpc-can's decoder.
inline constexpr const char* kFaultFlagNames[16] = {
    "accel_unknown", "accel_excluded", "state_stale", "heartbeat_stale", "fallback_x", "fallback_y",
    "overrun",       "bus_off",        "send_failed", "rx_rejected",     "slewing",    "planner_stale",
    "encode_failed", "non_finite",     "centre_held", "plan_refused"};
inline constexpr const char* kLatchedNames[4] = {"state_lost", "overruns", "heartbeat_lost", "enable_dropped"};

}  // namespace cmpc::proto
