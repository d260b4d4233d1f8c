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

namespace cmpc::proto {

constexpr std::uint16_t kDefaultBaseId = 0x100;
constexpr std::uint8_t kFrameDlc = 8;
constexpr std::uint8_t kCrcStartBit = 0;
constexpr std::uint8_t kCounterStartBit = 8;
constexpr std::uint8_t kFirstSignalBit = 12;
constexpr std::size_t kMaxSignalsPerMessage = 4;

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
};
constexpr std::size_t kMessageCount = 10;
constexpr std::size_t kAccelerometerCount = 4;

constexpr std::size_t index(Message m) { return static_cast<std::size_t>(m); }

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

  constexpr double min() const { return static_cast<double>(raw_min) * scale + offset; }
  constexpr double max() const { return static_cast<double>(raw_max) * scale + offset; }
};

struct MessageSpec {
  Message message;
  const char* name;         // DBC message name
  std::uint16_t id_offset;  // CAN identifier = base_id + id_offset
  std::int64_t period_ns;   // 0: sent on event
  std::int64_t timeout_ns;  // stale after this long without a good frame; 0: never stale
  const char* sender;       // DBC node
  const char* receiver;     // DBC node
  std::uint8_t first_signal;  // into kSignals
  std::uint8_t signal_count;
  const char* comment;
};

constexpr std::int64_t kMs = 1000000;
constexpr std::int64_t kControlPeriodNs = 10 * kMs;  // the paper's dt = 0.01 s

// 26-bit signed fields hold +-33.5 million counts: +-32 m at 1 um, +-20 m/s at 1 um/s.
constexpr std::int64_t kPositionRaw = 32000000;      // 32 m in um
constexpr std::int64_t kVelocityRaw = 20000000;      // 20 m/s in um/s
constexpr std::int64_t kAccelRaw = 20000000;         // 200 m/s^2 in 1e-5 m/s^2
constexpr std::int64_t kCounterRawMax = (std::int64_t{1} << 26) - 1;

// Supervisor command values (raw 0 is not a command and is rejected).
enum class SupervisorCommand : std::uint8_t { Enable = 1, Disable = 2, ResetFaults = 3 };
// Controller modes as the status frame reports them.
enum class ControllerMode : std::uint8_t { Disabled = 0, Enabled = 1, Degraded = 2, Faulted = 3 };

inline constexpr SignalSpec kSignals[] = {
    // SupervisorCommand
    {"Command", 16, 8, false, 1.0, 0.0, 1, 3, "", false, "1 enable, 2 disable, 3 reset faults"},
    // RobotStateX, RobotStateY: COM in the surface frame, from the state estimator
    {"ComPosition", 12, 26, true, 1e-6, 0.0, -kPositionRaw, kPositionRaw, "m", false, "COM position, surface frame"},
    {"ComVelocity", 38, 26, true, 1e-6, 0.0, -kVelocityRaw, kVelocityRaw, "m/s", false, "COM velocity, surface frame"},
    {"ComPosition", 12, 26, true, 1e-6, 0.0, -kPositionRaw, kPositionRaw, "m", false, "COM position, surface frame"},
    {"ComVelocity", 38, 26, true, 1e-6, 0.0, -kVelocityRaw, kVelocityRaw, "m/s", false, "COM velocity, surface frame"},
    // SurfaceAccel0..3
    {"AccelX", 12, 26, true, 1e-5, 0.0, -kAccelRaw, kAccelRaw, "m/s^2", false, "surface acceleration x"},
    {"AccelY", 38, 26, true, 1e-5, 0.0, -kAccelRaw, kAccelRaw, "m/s^2", false, "surface acceleration y"},
    {"AccelX", 12, 26, true, 1e-5, 0.0, -kAccelRaw, kAccelRaw, "m/s^2", false, "surface acceleration x"},
    {"AccelY", 38, 26, true, 1e-5, 0.0, -kAccelRaw, kAccelRaw, "m/s^2", false, "surface acceleration y"},
    {"AccelX", 12, 26, true, 1e-5, 0.0, -kAccelRaw, kAccelRaw, "m/s^2", false, "surface acceleration x"},
    {"AccelY", 38, 26, true, 1e-5, 0.0, -kAccelRaw, kAccelRaw, "m/s^2", false, "surface acceleration y"},
    {"AccelX", 12, 26, true, 1e-5, 0.0, -kAccelRaw, kAccelRaw, "m/s^2", false, "surface acceleration x"},
    {"AccelY", 38, 26, true, 1e-5, 0.0, -kAccelRaw, kAccelRaw, "m/s^2", false, "surface acceleration y"},
    // ZmpSetpoint
    {"ZmpX", 12, 26, true, 1e-6, 0.0, -kPositionRaw, kPositionRaw, "m", false, "ZMP setpoint x, surface frame"},
    {"ZmpY", 38, 26, true, 1e-6, 0.0, -kPositionRaw, kPositionRaw, "m", false, "ZMP setpoint y, surface frame"},
    // ControllerStatus: the last tick
    {"Mode", 12, 4, false, 1.0, 0.0, 0, 3, "", false, "0 disabled, 1 enabled, 2 degraded, 3 faulted"},
    {"FaultFlags", 16, 16, false, 1.0, 0.0, 0, 0xFFFF, "", false, "fault bit field, see firmware"},
    {"Iterations", 32, 12, false, 1.0, 0.0, 0, 4095, "", true, "QP iterations of the last solve, saturating"},
    {"SolveTime", 44, 20, false, 1.0, 0.0, 0, 1000000, "us", true, "last solve time, saturating at 1 s"},
    // ControllerCounters: monotonic since start, saturating
    {"DeadlineOverruns", 12, 26, false, 1.0, 0.0, 0, kCounterRawMax, "", true, "ticks that missed their deadline"},
    {"BoundViolations", 38, 26, false, 1.0, 0.0, 0, kCounterRawMax, "", true, "ticks whose ZMP left its bounds"},
};
constexpr std::size_t kSignalCount = sizeof(kSignals) / sizeof(kSignals[0]);

inline constexpr MessageSpec kMessages[kMessageCount] = {
    {Message::SupervisorCommand, "SupervisorCommand", 0x00, 0, 0, "SUPERVISOR", "CONTROLLER", 0, 1,
     "enable, disable, reset faults; sent on event"},
    {Message::RobotStateX, "RobotStateX", 0x08, kControlPeriodNs, 3 * kControlPeriodNs, "ESTIMATOR", "CONTROLLER", 1, 2,
     "COM state, x axis"},
    {Message::RobotStateY, "RobotStateY", 0x09, kControlPeriodNs, 3 * kControlPeriodNs, "ESTIMATOR", "CONTROLLER", 3, 2,
     "COM state, y axis"},
    {Message::SurfaceAccel0, "SurfaceAccel0", 0x10, kControlPeriodNs, 3 * kControlPeriodNs, "ACCEL0", "CONTROLLER", 5, 2,
     "surface accelerometer 0"},
    {Message::SurfaceAccel1, "SurfaceAccel1", 0x11, kControlPeriodNs, 3 * kControlPeriodNs, "ACCEL1", "CONTROLLER", 7, 2,
     "surface accelerometer 1"},
    {Message::SurfaceAccel2, "SurfaceAccel2", 0x12, kControlPeriodNs, 3 * kControlPeriodNs, "ACCEL2", "CONTROLLER", 9, 2,
     "surface accelerometer 2"},
    {Message::SurfaceAccel3, "SurfaceAccel3", 0x13, kControlPeriodNs, 3 * kControlPeriodNs, "ACCEL3", "CONTROLLER", 11, 2,
     "surface accelerometer 3"},
    {Message::ZmpSetpoint, "ZmpSetpoint", 0x20, kControlPeriodNs, 3 * kControlPeriodNs, "CONTROLLER", "ROBOT", 13, 2,
     "ZMP setpoint, surface frame"},
    {Message::ControllerStatus, "ControllerStatus", 0x28, kControlPeriodNs, 3 * kControlPeriodNs, "CONTROLLER",
     "SUPERVISOR", 15, 4, "controller status, frame 1 of 2: mode, faults, last solve"},
    {Message::ControllerCounters, "ControllerCounters", 0x29, 100 * kMs, 300 * kMs, "CONTROLLER", "SUPERVISOR", 19, 2,
     "controller status, frame 2 of 2: fault counters"},
};
constexpr std::uint16_t kMaxIdOffset = 0x29;

constexpr const MessageSpec& spec(Message m) { return kMessages[index(m)]; }
constexpr const SignalSpec& signal(Message m, std::size_t i) { return kSignals[spec(m).first_signal + i]; }

struct ProtocolConfig {
  std::uint16_t base_id = kDefaultBaseId;  // every identifier base_id + offset must stay 11-bit
};

constexpr bool valid(const ProtocolConfig& config) {
  return static_cast<std::uint32_t>(config.base_id) + kMaxIdOffset <= hal::CanFrame::kStandardIdMask;
}
constexpr std::uint32_t can_id(const ProtocolConfig& config, Message m) {
  return static_cast<std::uint32_t>(config.base_id) + spec(m).id_offset;
}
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

enum class EncodeStatus : std::uint8_t {
  Ok = 0,
  OutOfRange = 1,  // a value outside its signal's range (not a saturating counter)
  NotFinite = 2,   // NaN or infinity
  BadConfig = 3,   // base identifier too high for 11 bits
  BadMessage = 4,  // no such message (e.g. accelerometer index >= 4)
};

enum class DecodeStatus : std::uint8_t {
  Ok = 0,
  NotData = 1,       // extended, remote or error frame: never ours
  UnknownId = 2,     // standard identifier not in the table
  WrongDlc = 3,      // DLC other than 8
  CrcMismatch = 4,   // E2E CRC wrong: the frame is corrupted
  ReservedBits = 5,  // bits no signal uses are set
  OutOfRange = 6,    // a raw value outside its signal's range
  NotFinite = 7,     // a physical value that is not finite
  BadConfig = 8,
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
  }
  return "unknown";
}

// One decoded frame: the message, its alive counter and each signal in table order.
struct DecodedFrame {
  Message message = Message::SupervisorCommand;
  std::uint8_t counter = 0;
  std::int64_t raw[kMaxSignalsPerMessage] = {0, 0, 0, 0};
  double value[kMaxSignalsPerMessage] = {0.0, 0.0, 0.0, 0.0};  // physical, SI units of the table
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
};
struct ControllerStatusMsg {
  ControllerMode mode = ControllerMode::Disabled;
  std::uint16_t fault_flags = 0;
  std::uint32_t iterations = 0;     // saturates at 4095 on the wire
  std::uint32_t solve_time_us = 0;  // saturates at 1000000 on the wire
};
struct ControllerCountersMsg {
  std::uint32_t deadline_overruns = 0;  // saturate at 2^26 - 1 on the wire
  std::uint32_t bound_violations = 0;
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

// Typed views of a decoded frame: false (and `out` untouched) when it is another message.
[[nodiscard]] bool unpack(const DecodedFrame& f, SupervisorCommandMsg& out);
[[nodiscard]] bool unpack(const DecodedFrame& f, RobotStateMsg& out);
[[nodiscard]] bool unpack(const DecodedFrame& f, SurfaceAccelMsg& out);
[[nodiscard]] bool unpack(const DecodedFrame& f, ZmpSetpointMsg& out);
[[nodiscard]] bool unpack(const DecodedFrame& f, ControllerStatusMsg& out);
[[nodiscard]] bool unpack(const DecodedFrame& f, ControllerCountersMsg& out);

// A sender's alive counters, one per message: take() returns the counter for the next frame.
class SenderCounters {
 public:
  std::uint8_t take(Message m) {
    const std::uint8_t c = next_[index(m)];
    next_[index(m)] = next_counter(c);
    return c;
  }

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
};

// Decoding plus one E2eMonitor per message: classifies each frame (ok, corrupted, repeated,
// skipped), each message as stale after its timeout, and counts every class.
class ProtocolReceiver {
 public:
  explicit ProtocolReceiver(const ProtocolConfig& config = {});

  // Restarts every monitor at `now_ns` (each message must arrive within its timeout from here).
  void reset(std::int64_t now_ns);
  RxVerdict receive(const hal::TimestampedFrame& frame, DecodedFrame& out);
  // Updates every message's staleness at `now_ns`; returns how many are stale.
  std::size_t poll(std::int64_t now_ns);

  const E2eMonitor& monitor(Message m) const { return monitors_[index(m)]; }
  const ReceiverCounters& counters() const { return counters_; }
  const ProtocolConfig& config() const { return config_; }

 private:
  ProtocolConfig config_;
  E2eMonitor monitors_[kMessageCount];
  ReceiverCounters counters_{};
};

}  // namespace cmpc::proto
