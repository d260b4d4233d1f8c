// The controller's CAN wire protocol: classic CAN, 11-bit identifiers (base + offset), DLC 8,
// little-endian (Intel) scaled integers, E2E profile 1 in bytes 0..1 of every frame (e2e.hpp).
//
// ONE table, kMessages/kSignals below, drives the encoder, the decoder and the DBC that
// tools/can/cmpc-dbc writes (hal/protocol/cmpc.dbc). Physical value = raw * scale + offset; the
// range is the raw range [raw_min, raw_max] of the table, so a value one step beyond either limit
// is rejected by the encoder, and a raw value outside it by the decoder -- never clamped, except
// the counters marked `saturates`, which the encoder holds at their maximum.
//
// Layout of every frame: bits 0..7 CRC-8, bits 8..11 alive counter, signals from bit 12 up; bits
// no signal uses are zero, and a frame with any of them set is rejected.
//
// Fixed size, no heap, no exceptions, no OS, no <cmath>: the firmware and the bare-metal image
// link it. Every function is O(signals of one message) and re-entrant; the receiver is not
// thread-safe (one per receiving task).
#pragma once
#include <cstddef>
#include <cstdint>

#include "cmpc_hal/can_frame.hpp"
#include "cmpc_hal/e2e.hpp"
#include "cmpc_hal/fault_flags.hpp"

namespace cmpc::proto {

constexpr std::uint16_t kDefaultBaseId = 0x100;
constexpr std::uint8_t kFrameDlc = 8;
constexpr std::uint8_t kCrcStartBit = 0;
constexpr std::uint8_t kCounterStartBit = 8;
constexpr std::uint8_t kFirstSignalBit = 12;
constexpr std::size_t kMaxSignalsPerMessage = 6;

enum class Message : std::uint8_t {
  SupervisorCommand = 0,
  RobotStateX = 1,
  RobotStateY = 2,
  SurfaceAccel0 = 3,
  SurfaceAccel1 = 4,
  SurfaceAccel2 = 5,
  SurfaceAccel3 = 6,
  ZmpSetpoint = 7,
  ControllerStatus = 8,
  ControllerCounters = 9,
  SupervisorHeartbeat = 10,
  ControllerDiagnostics = 11,
  // A footstep plan (issue 18, contract section 12): a header, then per step a placement and a
  // timing frame; PlanStatus answers it.
  FootstepPlanHeader = 12,
  FootstepPlacement = 13,
  FootstepTiming = 14,
  PlanStatus = 15,
  // The planner's liveness: silent for its timeout while walking, the robot walks the steps it
  // has queued and stands (loop state finishing), never further.
  PlannerHeartbeat = 16,
};
constexpr std::size_t kMessageCount = 17;
constexpr std::size_t kAccelerometerCount = 4;

constexpr std::size_t index(Message m) { return static_cast<std::size_t>(m); }

// The frame that ends a sensor period's burst: the plant node sends it last, and a lock-step
// firmware (cmpc-fw --lockstep, cmpc-replay --lockstep) releases its tick on it.
constexpr Message kBurstEnd = Message::RobotStateY;

struct SignalSpec {
  const char* name;        // DBC signal name
  std::uint8_t start_bit;  // Intel numbering: bit b of byte i is i * 8 + b; the signal's LSB
  std::uint8_t width;      // bits
  bool is_signed;          // two's complement
  double scale;            // physical = raw * scale + offset
  double offset;
  std::int64_t raw_min;    // the range, in raw counts
  std::int64_t raw_max;
  const char* unit;
  bool saturates;          // a counter: the encoder holds values beyond the range at the limit
  const char* comment;
  // Value names (DBC "VAL_"): names[v - raw_min] for an enumeration, names[bit] for a bit field
  // (bit_field true; nullptr entries are unused bits); nullptr when the signal is a number.
  const char* const* names;
  std::uint8_t name_count;
  bool bit_field;
  // Multiplexing (DBC "M"/"mN"): a multiplexor signal, or a signal present only when the
  // message's multiplexor has the value mux_value (multiplexed true).
  bool multiplexor;
  bool multiplexed;
  std::uint8_t mux_value;

  constexpr double min() const { return static_cast<double>(raw_min) * scale + offset; }
  constexpr double max() const { return static_cast<double>(raw_max) * scale + offset; }
};

struct MessageSpec {
  Message message;
  const char* name;         // DBC message name
  std::uint16_t id_offset;  // CAN identifier = base_id + id_offset
  std::uint16_t period_ticks;  // sent every this many control periods; 0: sent on event
  const char* sender;       // DBC node
  const char* receiver;     // DBC node
  std::uint8_t first_signal;  // into kSignals
  std::uint8_t signal_count;
  const char* comment;
};

constexpr std::int64_t kMs = 1000000;
constexpr std::int64_t kDefaultPeriodNs = 10 * kMs;  // the paper's dt = 0.01 s
constexpr std::uint8_t kDefaultTimeoutPeriods = 3;
// A sporadic message's counter is trusted again after this long without a good frame (a
// restarted sender); libcanard's default transfer-ID timeout is 2 s.
constexpr std::int64_t kDefaultCounterTimeoutNs = 1000 * kMs;

// 26-bit signed fields hold +-33.5 million counts: +-32 m at 1 um, +-20 m/s at 1 um/s. The ZMP
// setpoint's 25-bit fields hold +-16 m (the two bits they leave carry Hold and Stop).
constexpr std::int64_t kPositionRaw = 32000000;      // 32 m in um
constexpr std::int64_t kZmpRaw = 16000000;           // 16 m in um
constexpr std::int64_t kVelocityRaw = 20000000;      // 20 m/s in um/s
constexpr std::int64_t kAccelRaw = 20000000;         // 200 m/s^2 in 1e-5 m/s^2
constexpr std::int64_t kCounterRawMax = (std::int64_t{1} << 26) - 1;
constexpr std::int64_t kDiagnosticRawMax = 0xFFFFFFFFll;

// Supervisor command values (raw 0 and 1 are not commands and are rejected: the enable is the
// heartbeat's EnableRequest, never a one-off command).
enum class SupervisorCommand : std::uint8_t { Disable = 2, ResetFaults = 3 };
inline constexpr const char* kCommandNames[] = {"disable", "reset_faults"};

// ControllerDiagnostics pages: one counter per frame, one page per tick, cycling. Each value is
// the loop's monotonic counter since start, saturating at 2^32 - 1 on the wire.
enum class DiagnosticPage : std::uint8_t {
  Ticks = 0,
  FramesReceived,
  FramesRejected,
  E2eCorrupted,       // summed over the messages the controller receives
  E2eRepeated,
  E2eWrongSequence,
  E2eLost,
  E2eStaleEvents,
  E2eRejected,        // CRC good, values refused
  FusionExcludedStale,  // summed over both axes
  FusionExcludedE2e,
  FusionExcludedBand,
  FusionExcludedRange,
  DeadlineOverruns,
  MissedPeriods,
  HardSolvedTicks,    // axis-ticks whose hard QP was solved
  FallbackTicks,      // axis-ticks on the formulation's fallback
  CentreHoldTicks,
  IterationCapHits,
  NonFiniteTicks,
  SafeStopEntries,
  StateStaleTicks,
  BusOffTicks,
  BusErrorFrames,     // error frames the CAN controller reported
  BusRxOverflows,
  SendFailures,
  EncodeFailures,
  // The start certificate configure() computed (firmware/include/cmpc_fw/start_gate.hpp): values,
  // not counters, each with its own scale and unit (diagnostic_page_spec below; the DBC's
  // Value_<page>). Constant after configure().
  StartVerdict,  // kStartVerdictNames
  StartWait,     // s: the certified extra initial double stance (applied under wait, needed under refuse)
  StartAMaxX,    // m/s^2: the largest a_max tick 0 carries with the configured T_init, x
  StartAMinX,    // m/s^2: the smallest a_min, x
  StartAMaxY,
  StartAMinY,
};
constexpr std::uint8_t kDiagnosticPageCount = 33;
inline constexpr const char* kDiagnosticPageNames[kDiagnosticPageCount] = {
    "ticks",           "frames_received",      "frames_rejected",     "e2e_corrupted",        "e2e_repeated",
    "e2e_wrong_sequence", "e2e_lost",          "e2e_stale_events",    "e2e_rejected",         "fusion_excluded_stale",
    "fusion_excluded_e2e", "fusion_excluded_band", "fusion_excluded_range", "deadline_overruns", "missed_periods",
    "hard_solved_ticks", "fallback_ticks",     "centre_hold_ticks",   "iteration_cap_hits",   "non_finite_ticks",
    "safe_stop_entries", "state_stale_ticks",  "bus_off_ticks",       "bus_error_frames",     "bus_rx_overflows",
    "send_failures",   "encode_failures",  "start_verdict",     "start_wait",           "start_a_max_x",
    "start_a_min_x",   "start_a_max_y",    "start_a_min_y"};

// What one page's Value means: a counter (scale 1, unsigned, no unit) or one of the start pages.
struct DiagnosticPageSpec {
  double scale;              // physical = raw x scale
  bool is_signed;            // Value's 32 bits are two's complement
  const char* unit;
  const char* const* names;  // an enumeration page's value names, raw 0 .. name_count - 1
  std::uint8_t name_count;
};
inline constexpr const char* kStartVerdictNames[] = {"not_checked", "ready", "wait", "refused", "impossible"};
constexpr std::uint8_t kStartVerdictCount = 5;
// The limit pages' raw values that are no number: every value is carried (the jerk bound
// saturates inside the allowance), or none is certified (policy none, or not even a_0: see the verdict).
constexpr std::int64_t kStartLimitUnlimited = 0x7FFFFFFF;
constexpr std::int64_t kStartLimitNone = -0x7FFFFFFF - 1;
constexpr double kStartLimitScale = 1e-5;  // m/s^2, AccelX's resolution
constexpr double kStartWaitScale = 1e-3;   // s

constexpr DiagnosticPageSpec diagnostic_page_spec(DiagnosticPage p) {
  if (p == DiagnosticPage::StartVerdict) return {1.0, false, "", kStartVerdictNames, kStartVerdictCount};
  if (p == DiagnosticPage::StartWait) return {kStartWaitScale, false, "s", nullptr, 0};
  if (static_cast<std::uint8_t>(p) >= static_cast<std::uint8_t>(DiagnosticPage::StartAMaxX) &&
      static_cast<std::uint8_t>(p) <= static_cast<std::uint8_t>(DiagnosticPage::StartAMinY))
    return {kStartLimitScale, true, "m/s^2", nullptr, 0};
  return {1.0, false, "", nullptr, 0};
}
// A signed page's raw value as Value carries it (two's complement in 32 bits), and back.
constexpr std::uint64_t diagnostic_raw_of_signed(std::int64_t raw) {
  return static_cast<std::uint64_t>(raw) & 0xFFFFFFFFull;
}
constexpr std::int64_t diagnostic_signed_raw(DiagnosticPage p, std::uint64_t value) {
  const std::int64_t v = static_cast<std::int64_t>(value & 0xFFFFFFFFull);
  return diagnostic_page_spec(p).is_signed && v > 0x7FFFFFFF ? v - (std::int64_t{1} << 32) : v;
}

// A numeric signal (no names, not multiplexed).
constexpr SignalSpec num(const char* name, std::uint8_t start, std::uint8_t width, bool is_signed, double scale,
                         std::int64_t lo, std::int64_t hi, const char* unit, bool saturates, const char* comment) {
  return {name, start, width, is_signed, scale, 0.0, lo, hi, unit, saturates, comment, nullptr, 0, false,
          false, false, 0};
}
// An enumeration or a bit field with its value names.
constexpr SignalSpec named(const char* name, std::uint8_t start, std::uint8_t width, std::int64_t lo, std::int64_t hi,
                           const char* comment, const char* const* names, std::uint8_t count, bool bit_field) {
  return {name, start, width, false, 1.0, 0.0, lo, hi, "", false, comment, names, count, bit_field,
          false, false, 0};
}

inline constexpr const char* kEnableNames[] = {"off", "on"};
// Footstep plans: at most kMaxPlanSteps steps per plan (the core's footstep queue capacity).
constexpr std::uint8_t kMaxPlanSteps = 16;
constexpr std::int64_t kFootPositionRaw = 524287;  // 20-bit signed at 0.1 mm: +-52.4 m
constexpr std::int64_t kYawRaw = 3142;             // 1 mrad: +-3.142 rad
inline constexpr const char* kFootNames[] = {"right", "left"};
// PlanStatus.Answer: core's PlanStatus values (core/include/cmpc/footstep_queue.hpp), 6 for
// "no plan answered yet" and 7 for a plan the firmware did not check: it takes plans only while
// the walk is enabled and the robot state fresh (loop states standing, running, finishing).
inline constexpr const char* kPlanAnswerNames[] = {"accepted",   "in_single_stance", "late",     "inconsistent",
                                                   "infeasible", "full",             "none_yet", "not_walking"};
constexpr std::uint8_t kPlanAnswerNone = 6;
constexpr std::uint8_t kPlanAnswerNotWalking = 7;
// PlanStatus.PlanClock: the plan clock (controller time, the footstep plans' time base) wraps.
constexpr std::int64_t kPlanClockRaw = (std::int64_t{1} << 23) - 1;  // 1 ms: 8388.607 s
inline constexpr const char* kFlagNames[] = {"no", "yes"};

inline constexpr SignalSpec kSignals[] = {
    // SupervisorCommand
    named("Command", 16, 8, 2, 3, "2 disable, 3 reset faults", kCommandNames, 2, false),
    // RobotStateX, RobotStateY: COM in the surface frame, from the state estimator
    num("ComPosition", 12, 26, true, 1e-6, -kPositionRaw, kPositionRaw, "m", false, "COM position, surface frame"),
    num("ComVelocity", 38, 26, true, 1e-6, -kVelocityRaw, kVelocityRaw, "m/s", false, "COM velocity, surface frame"),
    num("ComPosition", 12, 26, true, 1e-6, -kPositionRaw, kPositionRaw, "m", false, "COM position, surface frame"),
    num("ComVelocity", 38, 26, true, 1e-6, -kVelocityRaw, kVelocityRaw, "m/s", false, "COM velocity, surface frame"),
    // SurfaceAccel0..3
    num("AccelX", 12, 26, true, 1e-5, -kAccelRaw, kAccelRaw, "m/s^2", false, "surface acceleration x"),
    num("AccelY", 38, 26, true, 1e-5, -kAccelRaw, kAccelRaw, "m/s^2", false, "surface acceleration y"),
    num("AccelX", 12, 26, true, 1e-5, -kAccelRaw, kAccelRaw, "m/s^2", false, "surface acceleration x"),
    num("AccelY", 38, 26, true, 1e-5, -kAccelRaw, kAccelRaw, "m/s^2", false, "surface acceleration y"),
    num("AccelX", 12, 26, true, 1e-5, -kAccelRaw, kAccelRaw, "m/s^2", false, "surface acceleration x"),
    num("AccelY", 38, 26, true, 1e-5, -kAccelRaw, kAccelRaw, "m/s^2", false, "surface acceleration y"),
    num("AccelX", 12, 26, true, 1e-5, -kAccelRaw, kAccelRaw, "m/s^2", false, "surface acceleration x"),
    num("AccelY", 38, 26, true, 1e-5, -kAccelRaw, kAccelRaw, "m/s^2", false, "surface acceleration y"),
    // ZmpSetpoint
    num("ZmpX", 12, 25, true, 1e-6, -kZmpRaw, kZmpRaw, "m", false, "ZMP setpoint x, surface frame"),
    num("ZmpY", 37, 25, true, 1e-6, -kZmpRaw, kZmpRaw, "m", false, "ZMP setpoint y, surface frame"),
    named("Hold", 62, 1, 0, 1, "1: no fresh robot state, the last setpoint held", kFlagNames, 2, false),
    named("Stop", 63, 1, 0, 1, "1: a safe stop's setpoint (gait frozen, ZMP to the support's centre)", kFlagNames, 2,
          false),
    // ControllerStatus: the last tick
    named("State", 12, 4, 0, kLoopStateCount - 1, "the loop's state (firmware/include/cmpc_fw/loop_state.hpp)",
          kLoopStateNames, kLoopStateCount, false),
    named("FaultFlags", 16, 16, 0, 0xFFFF, "this tick's conditions, one bit each", kFaultFlagNames, 16, true),
    named("Latched", 32, 4, 0, 15, "why the loop is in safe stop, until a reset", kLatchedNames, 4, true),
    num("Iterations", 36, 12, false, 1.0, 0, 4095, "", true, "QP iterations, the larger of the two axes' solves"),
    num("TickTime", 48, 16, false, 1.0, 0, 65535, "us", true,
        "the previous tick's compute (drain, decode, fuse, both axes, encode, send)"),
    // ControllerCounters: monotonic since start, saturating
    num("DeadlineOverruns", 12, 26, false, 1.0, 0, kCounterRawMax, "", true, "ticks that missed their deadline"),
    num("BoundViolations", 38, 26, false, 1.0, 0, kCounterRawMax, "", true,
        "axis-ticks whose measured surface acceleration was outside [a_min, a_max] by more than the "
        "AccelX/AccelY resolution (1e-5 m/s^2)"),
    // SupervisorHeartbeat
    named("EnableRequest", 12, 1, 0, 1, "1: the supervisor asks the controller to walk", kEnableNames, 2, false),
    // ControllerDiagnostics: multiplexed by Page
    {"Page", 12, 8, false, 1.0, 0.0, 0, kDiagnosticPageCount - 1, "", false, "which counter (or start value) Value carries",
     kDiagnosticPageNames, kDiagnosticPageCount, false, true, false, 0},
    // One signal for the codec; the DBC lists it once per page (Value_<page> m<page>).
    {"Value", 20, 32, false, 1.0, 0.0, 0, kDiagnosticRawMax, "", true,
     "the page's counter, monotonic since start; the start_* pages: the start certificate, with their own scale and unit",
     nullptr, 0, false, false, true, 0},
    // FootstepPlanHeader
    num("PlanId", 12, 4, false, 1.0, 0, 15, "", false, "the plan this frame belongs to (a new id starts a new plan)"),
    num("StepCount", 16, 5, false, 1.0, 0, kMaxPlanSteps, "", false, "steps in the plan (0: stop after step FirstIndex - 1)"),
    num("FirstIndex", 21, 16, false, 1.0, 0, 65535, "", false, "the step index the plan replaces from (mod 65536)"),
    num("StartTime", 37, 27, false, 1e-3, 0, (std::int64_t{1} << 27) - 1, "s", false,
        "controller time at which step FirstIndex's single stance starts"),
    // FootstepPlacement
    num("PlanId", 12, 4, false, 1.0, 0, 15, "", false, "the plan this frame belongs to"),
    num("StepNumber", 16, 4, false, 1.0, 0, kMaxPlanSteps - 1, "", false, "the step's place in the plan (0: FirstIndex)"),
    named("Foot", 20, 1, 0, 1, "the swing foot", kFootNames, 2, false),
    num("FootX", 21, 20, true, 1e-4, -kFootPositionRaw, kFootPositionRaw, "m", false, "where the foot lands, surface frame x"),
    num("FootY", 41, 20, true, 1e-4, -kFootPositionRaw, kFootPositionRaw, "m", false, "where the foot lands, surface frame y"),
    // FootstepTiming
    num("PlanId", 12, 4, false, 1.0, 0, 15, "", false, "the plan this frame belongs to"),
    num("StepNumber", 16, 4, false, 1.0, 0, kMaxPlanSteps - 1, "", false, "the step's place in the plan (0: FirstIndex)"),
    num("SingleStance", 20, 12, false, 1e-3, 1, 4095, "s", false, "the step's single stance"),
    num("DoubleStance", 32, 12, false, 1e-3, 0, 4095, "s", false, "the double stance after it"),
    num("FootYaw", 44, 13, true, 1e-3, -kYawRaw, kYawRaw, "rad", false,
        "the landed foot's yaw in the surface frame (it enters as the axis-aligned box inside it)"),
    named("EndOfPlan", 57, 1, 0, 1, "1: the plan's last step", kFlagNames, 2, false),
    // PlanStatus
    num("PlanId", 12, 4, false, 1.0, 0, 15, "", false, "the plan answered"),
    named("Answer", 16, 3, 0, 7, "accepted, or why refused (core's PlanStatus; 7: not checked, not walking)",
          kPlanAnswerNames, 8, false),
    num("ActiveStep", 19, 16, false, 1.0, 0, 65535, "", false, "index of the step under way, or the next (mod 65536)"),
    num("StepsLeft", 35, 5, false, 1.0, 0, kMaxPlanSteps, "", false, "steps queued, the one under way included"),
    named("Walking", 40, 1, 0, 1, "1: a step is under way; 0: standing", kFlagNames, 2, false),
    num("PlanClock", 41, 23, false, 1e-3, 0, kPlanClockRaw, "s", false,
        "controller time, the plans' StartTime base, mod 8388.608 s (frozen outside running, holding, "
        "standing, finishing)"),
    // PlannerHeartbeat
    num("PlanId", 12, 4, false, 1.0, 0, 15, "", false, "the plan the planner last sent"),
};
constexpr std::size_t kSignalCount = sizeof(kSignals) / sizeof(kSignals[0]);

inline constexpr MessageSpec kMessages[kMessageCount] = {
    {Message::SupervisorCommand, "SupervisorCommand", 0x00, 0, "SUPERVISOR", "CONTROLLER", 0, 1,
     "disable, reset faults; sent on event"},
    {Message::RobotStateX, "RobotStateX", 0x08, 1, "ESTIMATOR", "CONTROLLER", 1, 2, "COM state, x axis"},
    {Message::RobotStateY, "RobotStateY", 0x09, 1, "ESTIMATOR", "CONTROLLER", 3, 2,
     "COM state, y axis; the last frame of a sensor period"},
    {Message::SurfaceAccel0, "SurfaceAccel0", 0x10, 1, "ACCEL0", "CONTROLLER", 5, 2, "surface accelerometer 0"},
    {Message::SurfaceAccel1, "SurfaceAccel1", 0x11, 1, "ACCEL1", "CONTROLLER", 7, 2, "surface accelerometer 1"},
    {Message::SurfaceAccel2, "SurfaceAccel2", 0x12, 1, "ACCEL2", "CONTROLLER", 9, 2, "surface accelerometer 2"},
    {Message::SurfaceAccel3, "SurfaceAccel3", 0x13, 1, "ACCEL3", "CONTROLLER", 11, 2, "surface accelerometer 3"},
    {Message::ZmpSetpoint, "ZmpSetpoint", 0x20, 1, "CONTROLLER", "ROBOT", 13, 4,
     "ZMP setpoint, surface frame; sent in the running, holding and safe-stop states only"},
    {Message::ControllerStatus, "ControllerStatus", 0x28, 1, "CONTROLLER", "SUPERVISOR", 17, 5,
     "controller status: state, faults, latched causes, last solve"},
    {Message::ControllerCounters, "ControllerCounters", 0x29, 10, "CONTROLLER", "SUPERVISOR", 22, 2,
     "controller fault counters"},
    {Message::SupervisorHeartbeat, "SupervisorHeartbeat", 0x01, 1, "SUPERVISOR", "CONTROLLER", 24, 1,
     "the supervisor's heartbeat and enable request; silent for the heartbeat timeout stops the robot"},
    {Message::ControllerDiagnostics, "ControllerDiagnostics", 0x2A, 1, "CONTROLLER", "SUPERVISOR", 25, 2,
     "the loop's counters, one page per frame, cycling"},
    {Message::FootstepPlanHeader, "FootstepPlanHeader", 0x30, 0, "PLANNER", "CONTROLLER", 27, 4,
     "a footstep plan's header; sent on event, then its steps' placement and timing frames"},
    {Message::FootstepPlacement, "FootstepPlacement", 0x31, 0, "PLANNER", "CONTROLLER", 31, 5,
     "one step of a plan: the swing foot and where it lands"},
    {Message::FootstepTiming, "FootstepTiming", 0x32, 0, "PLANNER", "CONTROLLER", 36, 6,
     "one step of a plan: its durations, the foot's yaw, the end-of-plan marker"},
    {Message::PlanStatus, "PlanStatus", 0x38, 1, "CONTROLLER", "PLANNER", 42, 6,
     "the answer to the last plan, the queue's state and the plan clock; sent every period when the gait "
     "comes from a planner"},
    {Message::PlannerHeartbeat, "PlannerHeartbeat", 0x14, 10, "PLANNER", "CONTROLLER", 48, 1,
     "the planner's heartbeat; silent for its timeout while walking, the robot finishes its queued steps "
     "and stands"},
};
constexpr std::uint16_t kMaxIdOffset = 0x38;

constexpr const MessageSpec& spec(Message m) { return kMessages[index(m)]; }
constexpr const SignalSpec& signal(Message m, std::size_t i) { return kSignals[spec(m).first_signal + i]; }

// The bus's configuration: identifiers and time. A periodic message is sent every period_ticks x
// period_ns and is stale after timeout_periods of its periods; a sporadic one is never stale and
// its counter resynchronises after counter_timeout_ns without a good frame. timeout_periods is
// 2..kMaxCounterJump + 1, so that a loss the counter cannot tell from a wrong sequence is caught
// as stale first.
struct ProtocolConfig {
  std::uint16_t base_id = kDefaultBaseId;  // every identifier base_id + offset must stay 11-bit
  std::int64_t period_ns = kDefaultPeriodNs;  // the control period (the loop refuses another)
  std::uint8_t timeout_periods = kDefaultTimeoutPeriods;
  std::int64_t counter_timeout_ns = kDefaultCounterTimeoutNs;
};

constexpr bool valid(const ProtocolConfig& config) {
  return static_cast<std::uint32_t>(config.base_id) + kMaxIdOffset <= hal::CanFrame::kStandardIdMask &&
         config.period_ns > 0 && config.period_ns <= 60000 * kMs && config.timeout_periods >= 2 &&
         config.timeout_periods <= kMaxCounterJump + 1 && config.counter_timeout_ns >= 0;
}
constexpr std::uint32_t can_id(const ProtocolConfig& config, Message m) {
  return static_cast<std::uint32_t>(config.base_id) + spec(m).id_offset;
}
constexpr std::int64_t period_ns(const ProtocolConfig& config, Message m) {
  return static_cast<std::int64_t>(spec(m).period_ticks) * config.period_ns;
}
// Stale after this long without a good frame; 0: never (sporadic).
constexpr std::int64_t timeout_ns(const ProtocolConfig& config, Message m) {
  return static_cast<std::int64_t>(config.timeout_periods) * period_ns(config, m);
}
// The counter is trusted again after this long without a good frame: the timeout of a periodic
// message, the configuration's counter timeout for a sporadic one.
constexpr std::int64_t counter_timeout_ns(const ProtocolConfig& config, Message m) {
  return spec(m).period_ticks > 0 ? timeout_ns(config, m) : config.counter_timeout_ns;
}
// Two node or message names are the same text (false for a null name).
constexpr bool same_name(const char* a, const char* b) {
  if (a == nullptr || b == nullptr) return false;
  for (; *a != '\0' && *a == *b; ++a, ++b) {
  }
  return *a == *b;
}
// The controller's node name in the table, and whether it receives message m.
inline constexpr const char* kControllerNode = "CONTROLLER";
constexpr bool received_by_controller(Message m) { return same_name(spec(m).receiver, kControllerNode); }
// The table's other receiving nodes.
inline constexpr const char* kRobotNode = "ROBOT";
inline constexpr const char* kSupervisorNode = "SUPERVISOR";
inline constexpr const char* kPlannerNode = "PLANNER";

// A set of the table's messages: bit index(m) for message m.
using MessageSet = std::uint32_t;
static_assert(kMessageCount <= 32, "a MessageSet holds one bit per message");
constexpr MessageSet message_bit(Message m) { return MessageSet{1} << index(m); }
constexpr bool contains(MessageSet set, Message m) { return (set & message_bit(m)) != 0; }
constexpr MessageSet kEveryMessage = static_cast<MessageSet>((std::uint64_t{1} << kMessageCount) - 1u);
constexpr std::size_t message_count(MessageSet set) {
  std::size_t n = 0;
  for (std::size_t k = 0; k < kMessageCount; ++k) n += (set >> k) & 1u;
  return n;
}
// The messages the table addresses to `node` (its receiver column).
constexpr MessageSet messages_received_by(const char* node) {
  MessageSet set = 0;
  for (const MessageSpec& m : kMessages)
    if (same_name(m.receiver, node)) set |= message_bit(m.message);
  return set;
}
constexpr MessageSet kControllerMessages = messages_received_by(kControllerNode);
static_assert(message_count(kControllerMessages) == 12, "the controller receives 12 of the table's messages");
// The message a standard identifier carries; false for an identifier not in the table.
constexpr bool message_for_id(const ProtocolConfig& config, std::uint32_t id, Message& out) {
  for (const MessageSpec& m : kMessages) {
    if (can_id(config, m.message) == id) {
      out = m.message;
      return true;
    }
  }
  return false;
}
// True for the data frame that ends a period's burst (kBurstEnd): a remote, extended or error
// frame with its identifier never is one.
constexpr bool is_burst_end(const ProtocolConfig& config, const hal::CanFrame& f) {
  return f.flags == 0 && f.dlc == kFrameDlc && f.id == can_id(config, kBurstEnd);
}

enum class EncodeStatus : std::uint8_t {
  Ok = 0,
  OutOfRange = 1,  // a value outside its signal's range (not a saturating counter)
  NotFinite = 2,   // NaN or infinity
  BadConfig = 3,   // base identifier too high for 11 bits
  BadMessage = 4,  // no such message (e.g. accelerometer index >= 4)
};

enum class DecodeStatus : std::uint8_t {
  Ok = 0,
  NotData = 1,       // extended, remote, error frame or any other flag set: never ours
  UnknownId = 2,     // standard identifier not in the table
  WrongDlc = 3,      // DLC other than 8
  CrcMismatch = 4,   // E2E CRC wrong: the frame is corrupted
  ReservedBits = 5,  // bits no signal uses are set
  OutOfRange = 6,    // a raw value outside its signal's range
  NotFinite = 7,     // a physical value that is not finite
  BadConfig = 8,
  NotReceived = 9,   // a message of the table that this receiver does not take (not addressed to it)
};

constexpr const char* to_string(DecodeStatus s) {
  switch (s) {
    case DecodeStatus::Ok: return "ok";
    case DecodeStatus::NotData: return "not_data";
    case DecodeStatus::UnknownId: return "unknown_id";
    case DecodeStatus::WrongDlc: return "wrong_dlc";
    case DecodeStatus::CrcMismatch: return "crc_mismatch";
    case DecodeStatus::ReservedBits: return "reserved_bits";
    case DecodeStatus::OutOfRange: return "out_of_range";
    case DecodeStatus::NotFinite: return "not_finite";
    case DecodeStatus::BadConfig: return "bad_config";
    case DecodeStatus::NotReceived: return "not_received";
  }
  return "unknown";
}

// One decoded frame: the message, its alive counter and each signal in table order.
struct DecodedFrame {
  Message message = Message::SupervisorCommand;
  std::uint8_t counter = 0;
  std::int64_t raw[kMaxSignalsPerMessage] = {};
  double value[kMaxSignalsPerMessage] = {};  // physical, SI units of the table
};

// Generic codec. `values` holds spec(m).signal_count physical values in table order. On success
// `out` is a complete data frame (id, DLC 8, CRC, counter); on failure `out` is left untouched.
[[nodiscard]] EncodeStatus encode(const ProtocolConfig& config, Message m, const double* values, std::uint8_t counter,
                                  hal::CanFrame& out);
// Stateless: checks flags, identifier, DLC, CRC, reserved bits and every value. `out` is written
// only when the result is Ok. The counter is not judged here; E2eMonitor / ProtocolReceiver do.
[[nodiscard]] DecodeStatus decode(const ProtocolConfig& config, const hal::CanFrame& frame, DecodedFrame& out);

// Typed messages, SI units.
enum class Axis : std::uint8_t { X = 0, Y = 1 };

struct SupervisorCommandMsg {
  SupervisorCommand command = SupervisorCommand::Disable;
};
struct RobotStateMsg {
  Axis axis = Axis::X;
  double com_position_m = 0.0;
  double com_velocity_mps = 0.0;
};
struct SurfaceAccelMsg {
  std::uint8_t sensor = 0;  // 0..3, each its own identifier
  double accel_x_mps2 = 0.0;
  double accel_y_mps2 = 0.0;
};
struct ZmpSetpointMsg {
  double x_m = 0.0;
  double y_m = 0.0;
  bool hold = false;  // no fresh robot state: the last setpoint held
  bool stop = false;  // a safe stop's setpoint
};
struct ControllerStatusMsg {
  LoopState state = LoopState::WaitingForState;
  std::uint16_t fault_flags = 0;    // FaultFlag bits
  std::uint8_t latched = 0;         // LatchedCause bits
  std::uint32_t iterations = 0;     // saturates at 4095 on the wire
  std::uint32_t tick_time_us = 0;   // saturates at 65535 on the wire
};
struct ControllerCountersMsg {
  std::uint32_t deadline_overruns = 0;  // saturate at 2^26 - 1 on the wire
  std::uint32_t bound_violations = 0;
};
struct SupervisorHeartbeatMsg {
  bool enable_request = false;
};
struct ControllerDiagnosticsMsg {
  DiagnosticPage page = DiagnosticPage::Ticks;
  std::uint64_t value = 0;  // saturates at 2^32 - 1 on the wire
};
struct FootstepPlanHeaderMsg {
  std::uint8_t plan_id = 0;        // 0..15
  std::uint8_t step_count = 0;     // 0..kMaxPlanSteps
  std::uint16_t first_index = 0;   // mod 65536
  double start_time_s = 0.0;       // 1 ms quanta, 0 .. 134217.727 s
};
struct FootstepPlacementMsg {
  std::uint8_t plan_id = 0;
  std::uint8_t step_number = 0;    // 0..kMaxPlanSteps - 1
  bool left = false;               // the swing foot
  double x_m = 0.0;                // 0.1 mm quanta, +-52.4287 m
  double y_m = 0.0;
};
struct FootstepTimingMsg {
  std::uint8_t plan_id = 0;
  std::uint8_t step_number = 0;
  double single_stance_s = 0.1;    // 1 ms quanta, 0.001 .. 4.095 s
  double double_stance_s = 0.0;    // 0 .. 4.095 s
  double yaw_rad = 0.0;            // 1 mrad quanta, +-3.142 rad
  bool end_of_plan = false;
};
struct PlanStatusMsg {
  std::uint8_t plan_id = 0;
  std::uint8_t answer = kPlanAnswerNone;  // kPlanAnswerNames
  std::uint16_t active_step = 0;
  std::uint8_t steps_left = 0;     // 0..kMaxPlanSteps
  bool walking = false;
  double plan_clock_s = 0.0;       // 1 ms quanta, mod 8388.608 s (the sender wraps it)
};
struct PlannerHeartbeatMsg {
  std::uint8_t plan_id = 0;        // 0..15
};

constexpr Message message_of(Axis axis) { return axis == Axis::X ? Message::RobotStateX : Message::RobotStateY; }
constexpr Message accel_message(std::uint8_t sensor) {
  return static_cast<Message>(index(Message::SurfaceAccel0) + sensor);
}

[[nodiscard]] EncodeStatus encode(const ProtocolConfig& c, const SupervisorCommandMsg& m, std::uint8_t counter,
                                  hal::CanFrame& out);
[[nodiscard]] EncodeStatus encode(const ProtocolConfig& c, const RobotStateMsg& m, std::uint8_t counter,
                                  hal::CanFrame& out);
[[nodiscard]] EncodeStatus encode(const ProtocolConfig& c, const SurfaceAccelMsg& m, std::uint8_t counter,
                                  hal::CanFrame& out);
[[nodiscard]] EncodeStatus encode(const ProtocolConfig& c, const ZmpSetpointMsg& m, std::uint8_t counter,
                                  hal::CanFrame& out);
[[nodiscard]] EncodeStatus encode(const ProtocolConfig& c, const ControllerStatusMsg& m, std::uint8_t counter,
                                  hal::CanFrame& out);
[[nodiscard]] EncodeStatus encode(const ProtocolConfig& c, const ControllerCountersMsg& m, std::uint8_t counter,
                                  hal::CanFrame& out);
[[nodiscard]] EncodeStatus encode(const ProtocolConfig& c, const SupervisorHeartbeatMsg& m, std::uint8_t counter,
                                  hal::CanFrame& out);
[[nodiscard]] EncodeStatus encode(const ProtocolConfig& c, const ControllerDiagnosticsMsg& m, std::uint8_t counter,
                                  hal::CanFrame& out);
[[nodiscard]] EncodeStatus encode(const ProtocolConfig& c, const FootstepPlanHeaderMsg& m, std::uint8_t counter,
                                  hal::CanFrame& out);
[[nodiscard]] EncodeStatus encode(const ProtocolConfig& c, const FootstepPlacementMsg& m, std::uint8_t counter,
                                  hal::CanFrame& out);
[[nodiscard]] EncodeStatus encode(const ProtocolConfig& c, const FootstepTimingMsg& m, std::uint8_t counter,
                                  hal::CanFrame& out);
[[nodiscard]] EncodeStatus encode(const ProtocolConfig& c, const PlannerHeartbeatMsg& m, std::uint8_t counter,
                                  hal::CanFrame& out);
[[nodiscard]] EncodeStatus encode(const ProtocolConfig& c, const PlanStatusMsg& m, std::uint8_t counter,
                                  hal::CanFrame& out);

// Typed views of a decoded frame: false (and `out` untouched) when it is another message.
[[nodiscard]] bool unpack(const DecodedFrame& f, SupervisorCommandMsg& out);
[[nodiscard]] bool unpack(const DecodedFrame& f, RobotStateMsg& out);
[[nodiscard]] bool unpack(const DecodedFrame& f, SurfaceAccelMsg& out);
[[nodiscard]] bool unpack(const DecodedFrame& f, ZmpSetpointMsg& out);
[[nodiscard]] bool unpack(const DecodedFrame& f, ControllerStatusMsg& out);
[[nodiscard]] bool unpack(const DecodedFrame& f, ControllerCountersMsg& out);
[[nodiscard]] bool unpack(const DecodedFrame& f, SupervisorHeartbeatMsg& out);
[[nodiscard]] bool unpack(const DecodedFrame& f, ControllerDiagnosticsMsg& out);
[[nodiscard]] bool unpack(const DecodedFrame& f, FootstepPlanHeaderMsg& out);
[[nodiscard]] bool unpack(const DecodedFrame& f, FootstepPlacementMsg& out);
[[nodiscard]] bool unpack(const DecodedFrame& f, FootstepTimingMsg& out);
[[nodiscard]] bool unpack(const DecodedFrame& f, PlanStatusMsg& out);
[[nodiscard]] bool unpack(const DecodedFrame& f, PlannerHeartbeatMsg& out);

// A sender's alive counters, one per message: take() returns the counter for the next frame.
class SenderCounters {
 public:
  std::uint8_t take(Message m) {
    const std::uint8_t c = next_[index(m)];
    next_[index(m)] = next_counter(c);
    return c;
  }
  // A restarted sender: message m's next counter is `counter`.
  void reset(Message m, std::uint8_t counter) { next_[index(m)] = static_cast<std::uint8_t>(counter % kCounterModulo); }

 private:
  std::uint8_t next_[kMessageCount] = {};
};

// What the receiver made of one frame. Use the data only when usable().
struct RxVerdict {
  DecodeStatus status = DecodeStatus::UnknownId;
  RxClass e2e = RxClass::Corrupted;  // meaningful when the identifier was known and the DLC right
  std::uint8_t lost = 0;             // frames lost before this one (RxClass::Skipped)
  bool usable() const { return status == DecodeStatus::Ok && (e2e == RxClass::Ok || e2e == RxClass::Skipped); }
};

// Frames the receiver refused before any message's monitor saw them.
struct ReceiverCounters {
  std::uint64_t not_data = 0;
  std::uint64_t unknown_id = 0;
  std::uint64_t wrong_dlc = 0;
  std::uint64_t bad_config = 0;    // the receiver's own configuration is invalid
  std::uint64_t not_received = 0;  // messages of the table outside the receiver's set
};

// A message outside a receiver's set: never fed, all counters zero, never stale.
inline constexpr E2eMonitor kIdleMonitor{};

namespace detail {
// The receiver's steps that do not depend on its message set (can_protocol.cpp).
// Flags, identifier, DLC: which message the frame is, or why it is none.
DecodeStatus classify_frame(const ProtocolConfig& config, const hal::CanFrame& frame, Message& m);
// CRC, reserved bits, values, then `monitor` judges the counter; `out` written only when usable.
RxVerdict check_frame(const hal::TimestampedFrame& in, Message m, E2eMonitor& monitor, DecodedFrame& out);
}  // namespace detail

// Decoding plus one E2eMonitor per message of the set `Messages` (a MessageSet, fixed at compile
// time; the slot of each message is a constexpr map): classifies each frame (ok, corrupted,
// repeated, skipped, wrong sequence, rejected), each message as stale after its timeout, and counts
// every class. A frame moves its message's state (alive counter, freshness) only when everything in
// it passed: CRC, reserved bits and every value; a rejected frame is counted and nothing else. A
// frame of a message outside the set is refused as NotReceived (counted, no monitor: a node's
// receive filters would not have passed it) and monitor() of such a message is kIdleMonitor.
// 104 B per monitor: a node keeps monitors for its own messages only (ControllerReceiver below).
template <MessageSet Messages>
class ReceiverFor {
  static_assert(Messages != 0 && (Messages & ~kEveryMessage) == 0, "a receiver takes some of the table's messages");

 public:
  static constexpr MessageSet kReceived = Messages;
  static constexpr std::size_t kSlots = message_count(Messages);

  explicit ReceiverFor(const ProtocolConfig& config = {}) { configure(config); }
  // As constructed with `config`, in place: no temporary receiver (every monitor) on the stack.
  // Out of line: inlined, its loop would sit in the caller's frame (the firmware's configure()).
  [[gnu::noinline]] void configure(const ProtocolConfig& config) {
    config_ = config;
    counters_ = ReceiverCounters{};
    for (std::size_t k = 0; k < kMessageCount; ++k) {
      const std::uint8_t s = kSlotOf.slot[k];
      const Message m = kMessages[k].message;
      if (s != kNoSlot) monitors_[s] = E2eMonitor(timeout_ns(config, m), counter_timeout_ns(config, m));
    }
  }

  // Restarts every monitor at `now_ns` (each message must arrive within its timeout from here).
  void reset(std::int64_t now_ns) {
    for (E2eMonitor& m : monitors_) m.reset(now_ns);
  }
  RxVerdict receive(const hal::TimestampedFrame& frame, DecodedFrame& out) {
    RxVerdict verdict;
    Message m{};
    verdict.status = detail::classify_frame(config_, frame.frame, m);
    switch (verdict.status) {
      case DecodeStatus::Ok: break;
      case DecodeStatus::NotData: ++counters_.not_data; return verdict;
      case DecodeStatus::WrongDlc: ++counters_.wrong_dlc; return verdict;
      case DecodeStatus::BadConfig: ++counters_.bad_config; return verdict;
      default: ++counters_.unknown_id; return verdict;
    }
    const std::uint8_t s = kSlotOf.slot[index(m)];
    if (s == kNoSlot) {
      ++counters_.not_received;
      verdict.status = DecodeStatus::NotReceived;
      return verdict;
    }
    return detail::check_frame(frame, m, monitors_[s], out);
  }
  // Updates every message's staleness at `now_ns`; returns how many are stale.
  std::size_t poll(std::int64_t now_ns) {
    std::size_t stale = 0;
    for (E2eMonitor& m : monitors_) stale += m.poll(now_ns) ? 1u : 0u;
    return stale;
  }

  static constexpr bool receives(Message m) { return contains(Messages, m); }
  const E2eMonitor& monitor(Message m) const {
    const std::uint8_t s = index(m) < kMessageCount ? kSlotOf.slot[index(m)] : kNoSlot;
    return s == kNoSlot ? kIdleMonitor : monitors_[s];
  }
  const ReceiverCounters& counters() const { return counters_; }
  const ProtocolConfig& config() const { return config_; }

 private:
  static constexpr std::uint8_t kNoSlot = 0xFF;
  struct SlotMap {
    std::uint8_t slot[kMessageCount];
  };
  static constexpr SlotMap slot_map() {
    SlotMap map{};
    std::uint8_t next = 0;
    for (std::size_t k = 0; k < kMessageCount; ++k) map.slot[k] = ((Messages >> k) & 1u) != 0 ? next++ : kNoSlot;
    return map;
  }
  static constexpr SlotMap kSlotOf = slot_map();

  ProtocolConfig config_;
  E2eMonitor monitors_[kSlots];
  ReceiverCounters counters_{};
};

// Every message of the table: a bus tool's receiver (cmpc-can monitor) and the default.
using ProtocolReceiver = ReceiverFor<kEveryMessage>;
// One node's receiver: monitors for the messages the table addresses to it, and no other.
using ControllerReceiver = ReceiverFor<kControllerMessages>;

}  // namespace cmpc::proto
