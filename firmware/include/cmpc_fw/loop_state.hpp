// The loop's state machine: named states (proto::LoopState, on the wire in ControllerStatus.State),
// latched fault causes (proto::LatchedCause, ControllerStatus.Latched) and ONE transition function.
// ODrive's AxisState, ros2_control's lifecycle and AUTOSAR's E2E state machine are the models.
//
// Events of a tick (LoopEvent bits, computed after the tick's frames are drained):
//   F  inputs fresh: both robot states within state_max_age_ns and the accelerometers fused on
//      both axes
//   S  both robot states within state_max_age_ns
//   T  a robot state older than safe_after_stale_ns (state timed out)
//   E  a heartbeat within heartbeat_timeout_ns asks to walk (EnableRequest = 1); E counts only
//      without H (the table reads "E" as "E and not H", "!E" as "not E, or H")
//   H  no heartbeat within heartbeat_timeout_ns (heartbeat lost)
//   D  a supervisor Disable this tick
//   R  a supervisor ResetFaults this tick
//   O  overrun_limit deadline overruns in a row
//   L  a cause is latched (an input: the latched set is part of the machine's state)
//   C  the start is certified: the start policy (loop_settings.hpp, StartPolicy) lets the walk
//      start -- policy none, or core's start certificate holds for the configured bounds with the
//      configured initial stance (refuse) or with one extended by at most max_wait (wait); decided
//      at configure(), so under refuse or an over-long wait the loop stays in Standby
//   G  the gait comes from a planner (settings.gait_source = Planner; constant after configure())
//   W  a step is under way or queued (the footstep queue after this tick's plan and clock)
//   P  a planner heartbeat within planner_timeout_ns
//
// Transitions, first matching row wins ("-": stays; latch: the cause added to the latched set;
// clear: the latched set emptied; in WaitingForState, Standby and Disabled an R clears the
// latched set whichever row applies, except the rows into Running, which need it empty already):
//   state            | condition            | next             | latch / clear
//   any              | D                    | Disabled         |
//   WaitingForState  | F and E and C and !L | Running          |
//                    | F                    | Standby          |
//                    | R                    | -                | clear
//   Standby          | !F                   | WaitingForState  |
//                    | E and C and !L       | Running          |
//                    | R                    | -                | clear
//   Running, Holding,| H                    | SafeStop         | heartbeat_lost
//   Standing,        | !E                   | SafeStop         | enable_dropped
//   Finishing        | O                    | SafeStop         | overruns
//                    | T                    | SafeStop         | state_lost
//                    | !S                   | Holding          |
//                    | (S)                  | walk             |
//   SafeStop         | R and F and E        | walk             | clear
//                    | H / O / T            | -                | heartbeat_lost / overruns / state_lost
//   Disabled         | !E                   | Standby if F, else WaitingForState |
//                    | R                    | -                | clear
// where "Running" out of WaitingForState and Standby, and "walk", are: Running without G; with G,
// Standing if !W, else Running if P, else Finishing. So with a planner the robot stands until a plan's
// steps are queued, walks them, and stands at their end; a silent planner (!P) walks only what is
// queued (Finishing) and stands; a planner that speaks again takes Finishing back to Running.
// So: no setpoint before an enable that comes while every input is fresh, the start is certified
// and nothing is latched (a reset out of SafeStop resumes a walk that was started: no C needed);
// the enable is a level the heartbeat keeps alive, and after a Disable it must be withdrawn
// (EnableRequest 0 or the heartbeat gone) and renewed; every loss while walking ends in SafeStop,
// which only a reset with fresh inputs and a live enable leaves (or a Disable).
// Setpoints: Running (the controller's), Holding (the last one, Hold set), SafeStop (Stop set);
// none in the other states. Every change of the setpoint's source is rate-limited (control_loop.hpp).
#pragma once
#include <cstdint>

#include "cmpc_hal/fault_flags.hpp"

namespace cmpc::fw {

using proto::LoopState;

enum LoopEvent : std::uint16_t {
  kEventInputsFresh = 1u << 0,    // F
  kEventStateFresh = 1u << 1,     // S
  kEventStateTimedOut = 1u << 2,  // T
  kEventEnable = 1u << 3,         // E
  kEventHeartbeatLost = 1u << 4,  // H
  kEventDisable = 1u << 5,        // D
  kEventReset = 1u << 6,          // R
  kEventOverruns = 1u << 7,       // O
  kEventLatched = 1u << 8,        // L
  kEventStartCertified = 1u << 9, // C
  kEventPlannerGait = 1u << 10,   // G
  kEventStepsQueued = 1u << 11,   // W
  kEventPlannerAlive = 1u << 12,  // P
};
constexpr int kLoopEventCount = 13;

struct Transition {
  LoopState next = LoopState::WaitingForState;
  std::uint8_t latch = 0;      // proto::LatchedCause bits to add
  bool clear_latched = false;  // the latched set is emptied (before `latch` is added)
};

namespace detail {
constexpr bool has(std::uint16_t events, LoopEvent e) { return (events & e) != 0; }
// The enable counts only with a live heartbeat (E without H), whatever the caller passes.
constexpr bool enabled(std::uint16_t events) { return has(events, kEventEnable) && !has(events, kEventHeartbeatLost); }
constexpr Transition to(LoopState s, std::uint8_t latch = 0, bool clear = false) { return Transition{s, latch, clear}; }

// The walking state the gait's source and the queue call for ("walk" in the table).
constexpr LoopState walk(std::uint16_t ev) {
  if (!has(ev, kEventPlannerGait)) return LoopState::Running;
  if (!has(ev, kEventStepsQueued)) return LoopState::Standing;
  return has(ev, kEventPlannerAlive) ? LoopState::Running : LoopState::Finishing;
}

// Running and Holding: every loss ends the walk in a safe stop.
constexpr Transition walking(std::uint16_t ev) {
  if (has(ev, kEventHeartbeatLost)) return to(LoopState::SafeStop, proto::kLatchedHeartbeatLost);
  if (!enabled(ev)) return to(LoopState::SafeStop, proto::kLatchedEnableDropped);
  if (has(ev, kEventOverruns)) return to(LoopState::SafeStop, proto::kLatchedOverruns);
  if (has(ev, kEventStateTimedOut)) return to(LoopState::SafeStop, proto::kLatchedStateLost);
  return to(has(ev, kEventStateFresh) ? walk(ev) : LoopState::Holding);
}

constexpr Transition safe_stop(std::uint16_t ev) {
  if (has(ev, kEventReset) && has(ev, kEventInputsFresh) && enabled(ev))
    return to(walk(ev), 0, true);
  std::uint8_t latch = 0;
  if (has(ev, kEventHeartbeatLost)) latch |= proto::kLatchedHeartbeatLost;
  if (has(ev, kEventOverruns)) latch |= proto::kLatchedOverruns;
  if (has(ev, kEventStateTimedOut)) latch |= proto::kLatchedStateLost;
  return to(LoopState::SafeStop, latch);
}
}  // namespace detail

// The table above, and nothing else: every state change of the loop goes through here.
constexpr Transition next_state(LoopState state, std::uint16_t events) {
  using detail::has;
  using detail::to;
  const bool reset = has(events, kEventReset);
  if (has(events, kEventDisable)) return to(LoopState::Disabled);
  switch (state) {
    case LoopState::WaitingForState:
      if (has(events, kEventInputsFresh) && detail::enabled(events) && has(events, kEventStartCertified) &&
          !has(events, kEventLatched))
        return to(detail::walk(events));
      if (has(events, kEventInputsFresh)) return to(LoopState::Standby, 0, reset);
      return to(state, 0, reset);
    case LoopState::Standby:
      if (!has(events, kEventInputsFresh)) return to(LoopState::WaitingForState, 0, reset);
      if (detail::enabled(events) && has(events, kEventStartCertified) && !has(events, kEventLatched))
        return to(detail::walk(events));
      return to(state, 0, reset);
    case LoopState::Running:
    case LoopState::Holding:
    case LoopState::Standing:
    case LoopState::Finishing: return detail::walking(events);
    case LoopState::SafeStop: return detail::safe_stop(events);
    case LoopState::Disabled:
      if (!detail::enabled(events))
        return to(has(events, kEventInputsFresh) ? LoopState::Standby : LoopState::WaitingForState, 0, reset);
      return to(state, 0, reset);
  }
  return to(LoopState::SafeStop);
}

// The states that send a setpoint.
constexpr bool sends_setpoint(LoopState s) {
  return s == LoopState::Running || s == LoopState::Holding || s == LoopState::SafeStop || s == LoopState::Standing ||
         s == LoopState::Finishing;
}
// The states in which the controller runs on fresh inputs (a footstep plan is checked only there).
constexpr bool walking_state(LoopState s) {
  return s == LoopState::Running || s == LoopState::Standing || s == LoopState::Finishing;
}

}  // namespace cmpc::fw
