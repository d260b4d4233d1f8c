// The table-driven codec and receiver of can_protocol.hpp. No heap, no exceptions, no <cmath>.
#include "cmpc_hal/can_protocol.hpp"

namespace cmpc::proto {
namespace {

constexpr bool finite(double v) { return v == v && v - v == 0.0; }

constexpr std::uint64_t width_mask(std::uint8_t width) {
  return width >= 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << width) - 1u;
}

// Bits of the frame that message m uses: CRC, counter and its signals.
constexpr std::uint64_t used_bits(Message m) {
  std::uint64_t used = 0xFFFu;  // CRC and counter
  for (std::size_t i = 0; i < spec(m).signal_count; ++i) {
    const SignalSpec& s = signal(m, i);
    used |= width_mask(s.width) << s.start_bit;
  }
  return used;
}

// The table's own consistency, checked at compile time: signals fit the frame and their raw range
// fits their width, no two overlap, every message has at most kMaxSignalsPerMessage signals, the
// messages are listed in enum order and their offsets distinct.
constexpr bool table_is_consistent() {
  for (std::size_t k = 0; k < kMessageCount; ++k) {
    const MessageSpec& m = kMessages[k];
    if (index(m.message) != k || m.signal_count > kMaxSignalsPerMessage || m.id_offset > kMaxIdOffset) return false;
    if (m.first_signal + m.signal_count > kSignalCount) return false;
    std::uint64_t used = 0xFFFu;
    for (std::size_t i = 0; i < m.signal_count; ++i) {
      const SignalSpec& s = kSignals[m.first_signal + i];
      if (s.width == 0 || s.width > 52 || s.start_bit < kFirstSignalBit || s.start_bit + s.width > 64) return false;
      const std::uint64_t bits = width_mask(s.width) << s.start_bit;
      if ((used & bits) != 0) return false;
      used |= bits;
      const std::int64_t lo = s.is_signed ? -(std::int64_t{1} << (s.width - 1)) : 0;
      const std::int64_t hi = s.is_signed ? (std::int64_t{1} << (s.width - 1)) - 1 : (std::int64_t{1} << s.width) - 1;
      if (s.raw_min < lo || s.raw_max > hi || s.raw_min > s.raw_max || !(s.scale > 0.0)) return false;
      // Names: one per value of an enumeration, one per bit of a bit field (name_count 0: a number;
      // counted, not compared with nullptr, which a sanitised build cannot fold at compile time).
      if (s.name_count > 0 && !s.bit_field && s.name_count != s.raw_max - s.raw_min + 1) return false;
      if (s.name_count > 0 && s.bit_field && (s.name_count != s.width || s.raw_min != 0)) return false;
    }
    for (std::size_t j = 0; j < k; ++j) {
      if (kMessages[j].id_offset == m.id_offset) return false;
    }
  }
  return true;
}
static_assert(table_is_consistent(), "the protocol table is inconsistent (overlap, width, range or order)");

std::uint64_t load_le(const std::uint8_t (&data)[8]) {
  std::uint64_t word = 0;
  for (int i = 7; i >= 0; --i) word = (word << 8) | data[i];
  return word;
}

void store_le(std::uint64_t word, std::uint8_t (&data)[8]) {
  for (std::uint8_t& byte : data) {
    byte = static_cast<std::uint8_t>(word & 0xFFu);
    word >>= 8;
  }
}

// Physical value to raw counts, rounding half away from zero; false when out of range or not finite.
EncodeStatus to_raw(const SignalSpec& s, double value, std::int64_t& raw) {
  if (!finite(value)) return EncodeStatus::NotFinite;
  const double q = (value - s.offset) / s.scale;
  if (!finite(q)) return EncodeStatus::NotFinite;
  // Compare in double before converting: a huge q must not reach the integer conversion.
  if (q < static_cast<double>(s.raw_min) - 0.5 || q > static_cast<double>(s.raw_max) + 0.5) {
    if (!s.saturates) return EncodeStatus::OutOfRange;
    raw = q < 0.0 ? s.raw_min : s.raw_max;
    return EncodeStatus::Ok;
  }
  const std::int64_t r = q >= 0.0 ? static_cast<std::int64_t>(q + 0.5) : -static_cast<std::int64_t>(-q + 0.5);
  if (r < s.raw_min || r > s.raw_max) {
    if (!s.saturates) return EncodeStatus::OutOfRange;
    raw = r < s.raw_min ? s.raw_min : s.raw_max;
    return EncodeStatus::Ok;
  }
  raw = r;
  return EncodeStatus::Ok;
}

std::int64_t extract(const SignalSpec& s, std::uint64_t word) {
  const std::uint64_t bits = (word >> s.start_bit) & width_mask(s.width);
  if (s.is_signed && (bits >> (s.width - 1)) != 0) {
    return static_cast<std::int64_t>(bits) - (std::int64_t{1} << s.width);
  }
  return static_cast<std::int64_t>(bits);
}

// The checks after a good CRC: reserved bits, then every value.
DecodeStatus decode_values(Message m, const hal::CanFrame& frame, DecodedFrame& out) {
  const std::uint64_t word = load_le(frame.data);
  if ((word & ~used_bits(m)) != 0) return DecodeStatus::ReservedBits;
  DecodedFrame result;
  result.message = m;
  result.counter = static_cast<std::uint8_t>(frame.data[1] & 0x0Fu);
  for (std::size_t i = 0; i < spec(m).signal_count; ++i) {
    const SignalSpec& s = signal(m, i);
    const std::int64_t raw = extract(s, word);
    if (raw < s.raw_min || raw > s.raw_max) return DecodeStatus::OutOfRange;
    const double value = static_cast<double>(raw) * s.scale + s.offset;
    if (!finite(value)) return DecodeStatus::NotFinite;
    result.raw[i] = raw;
    result.value[i] = value;
  }
  out = result;
  return DecodeStatus::Ok;
}

}  // namespace

namespace detail {

// The checks that need no CRC: what kind of frame, which message, DLC.
DecodeStatus classify_frame(const ProtocolConfig& config, const hal::CanFrame& frame, Message& m) {
  if (!valid(config)) return DecodeStatus::BadConfig;
  // Any flag (extended, remote, error or one this code does not know) makes it not ours.
  if (frame.flags != 0) return DecodeStatus::NotData;
  if (!message_for_id(config, frame.id, m)) return DecodeStatus::UnknownId;
  if (frame.dlc != kFrameDlc) return DecodeStatus::WrongDlc;
  return DecodeStatus::Ok;
}

// Every check first, then the monitor: a frame that fails any of them leaves the message's alive
// counter and freshness where they were (a CRC-good frame with a bad value cannot make the next
// genuine frames look repeated, nor keep a silent sender looking alive).
RxVerdict check_frame(const hal::TimestampedFrame& in, Message m, E2eMonitor& monitor, DecodedFrame& out) {
  RxVerdict verdict;
  if (in.frame.data[0] != e2e_crc(in.frame.id, in.frame.data)) {
    verdict.status = DecodeStatus::CrcMismatch;
    verdict.e2e = monitor.on_corrupted(in.rx_time_ns);
    return verdict;
  }
  DecodedFrame decoded;
  verdict.status = decode_values(m, in.frame, decoded);
  if (verdict.status != DecodeStatus::Ok) {
    monitor.note_rejected();
    verdict.e2e = RxClass::Rejected;
    return verdict;
  }
  verdict.e2e = monitor.on_frame(decoded.counter, in.rx_time_ns, verdict.lost);
  if (verdict.usable()) out = decoded;
  return verdict;
}

}  // namespace detail

EncodeStatus encode(const ProtocolConfig& config, Message m, const double* values, std::uint8_t counter,
                    hal::CanFrame& out) {
  if (!valid(config)) return EncodeStatus::BadConfig;
  if (index(m) >= kMessageCount || values == nullptr) return EncodeStatus::BadMessage;
  std::uint64_t word = static_cast<std::uint64_t>(counter % kCounterModulo) << kCounterStartBit;
  for (std::size_t i = 0; i < spec(m).signal_count; ++i) {
    const SignalSpec& s = signal(m, i);
    std::int64_t raw = 0;
    const EncodeStatus st = to_raw(s, values[i], raw);
    if (st != EncodeStatus::Ok) return st;
    word |= (static_cast<std::uint64_t>(raw) & width_mask(s.width)) << s.start_bit;
  }
  hal::CanFrame frame;
  frame.id = can_id(config, m);
  frame.dlc = kFrameDlc;
  frame.flags = 0;
  store_le(word, frame.data);
  frame.data[0] = e2e_crc(frame.id, frame.data);
  out = frame;
  return EncodeStatus::Ok;
}

DecodeStatus decode(const ProtocolConfig& config, const hal::CanFrame& frame, DecodedFrame& out) {
  Message m{};
  const DecodeStatus st = detail::classify_frame(config, frame, m);
  if (st != DecodeStatus::Ok) return st;
  if (frame.data[0] != e2e_crc(frame.id, frame.data)) return DecodeStatus::CrcMismatch;
  return decode_values(m, frame, out);
}

namespace {
double flag(bool b) { return b ? 1.0 : 0.0; }
}  // namespace

EncodeStatus encode(const ProtocolConfig& c, const SupervisorCommandMsg& m, std::uint8_t counter, hal::CanFrame& out) {
  const double v[] = {static_cast<double>(m.command)};
  return encode(c, Message::SupervisorCommand, v, counter, out);
}
EncodeStatus encode(const ProtocolConfig& c, const RobotStateMsg& m, std::uint8_t counter, hal::CanFrame& out) {
  if (m.axis != Axis::X && m.axis != Axis::Y) return EncodeStatus::BadMessage;
  const double v[] = {m.com_position_m, m.com_velocity_mps};
  return encode(c, message_of(m.axis), v, counter, out);
}
EncodeStatus encode(const ProtocolConfig& c, const SurfaceAccelMsg& m, std::uint8_t counter, hal::CanFrame& out) {
  if (m.sensor >= kAccelerometerCount) return EncodeStatus::BadMessage;
  const double v[] = {m.accel_x_mps2, m.accel_y_mps2};
  return encode(c, accel_message(m.sensor), v, counter, out);
}
EncodeStatus encode(const ProtocolConfig& c, const ZmpSetpointMsg& m, std::uint8_t counter, hal::CanFrame& out) {
  const double v[] = {m.x_m, m.y_m, flag(m.hold), flag(m.stop)};
  return encode(c, Message::ZmpSetpoint, v, counter, out);
}
EncodeStatus encode(const ProtocolConfig& c, const ControllerStatusMsg& m, std::uint8_t counter, hal::CanFrame& out) {
  const double v[] = {static_cast<double>(m.state), static_cast<double>(m.fault_flags),
                      static_cast<double>(m.latched), static_cast<double>(m.iterations),
                      static_cast<double>(m.tick_time_us)};
  return encode(c, Message::ControllerStatus, v, counter, out);
}
EncodeStatus encode(const ProtocolConfig& c, const ControllerCountersMsg& m, std::uint8_t counter,
                    hal::CanFrame& out) {
  const double v[] = {static_cast<double>(m.deadline_overruns), static_cast<double>(m.bound_violations)};
  return encode(c, Message::ControllerCounters, v, counter, out);
}
EncodeStatus encode(const ProtocolConfig& c, const SupervisorHeartbeatMsg& m, std::uint8_t counter,
                    hal::CanFrame& out) {
  const double v[] = {flag(m.enable_request)};
  return encode(c, Message::SupervisorHeartbeat, v, counter, out);
}
EncodeStatus encode(const ProtocolConfig& c, const ControllerDiagnosticsMsg& m, std::uint8_t counter,
                    hal::CanFrame& out) {
  if (static_cast<std::uint8_t>(m.page) >= kDiagnosticPageCount) return EncodeStatus::BadMessage;
  // Exact in double up to 2^53; beyond 2^32 - 1 the encoder saturates.
  const double value = m.value > 0xFFFFFFFFull ? 4294967295.0 : static_cast<double>(m.value);
  const double v[] = {static_cast<double>(m.page), value};
  return encode(c, Message::ControllerDiagnostics, v, counter, out);
}

EncodeStatus encode(const ProtocolConfig& c, const FootstepPlanHeaderMsg& m, std::uint8_t counter, hal::CanFrame& out) {
  const double v[] = {static_cast<double>(m.plan_id), static_cast<double>(m.step_count),
                      static_cast<double>(m.first_index), m.start_time_s};
  return encode(c, Message::FootstepPlanHeader, v, counter, out);
}
EncodeStatus encode(const ProtocolConfig& c, const FootstepPlacementMsg& m, std::uint8_t counter, hal::CanFrame& out) {
  const double v[] = {static_cast<double>(m.plan_id), static_cast<double>(m.step_number), flag(m.left), m.x_m, m.y_m};
  return encode(c, Message::FootstepPlacement, v, counter, out);
}
EncodeStatus encode(const ProtocolConfig& c, const FootstepTimingMsg& m, std::uint8_t counter, hal::CanFrame& out) {
  const double v[] = {static_cast<double>(m.plan_id), static_cast<double>(m.step_number), m.single_stance_s,
                      m.double_stance_s, m.yaw_rad, flag(m.end_of_plan)};
  return encode(c, Message::FootstepTiming, v, counter, out);
}
EncodeStatus encode(const ProtocolConfig& c, const PlanStatusMsg& m, std::uint8_t counter, hal::CanFrame& out) {
  const double v[] = {static_cast<double>(m.plan_id), static_cast<double>(m.answer),
                      static_cast<double>(m.active_step), static_cast<double>(m.steps_left), flag(m.walking),
                      m.plan_clock_s};
  return encode(c, Message::PlanStatus, v, counter, out);
}
EncodeStatus encode(const ProtocolConfig& c, const PlannerHeartbeatMsg& m, std::uint8_t counter, hal::CanFrame& out) {
  const double v[] = {static_cast<double>(m.plan_id)};
  return encode(c, Message::PlannerHeartbeat, v, counter, out);
}

bool unpack(const DecodedFrame& f, SupervisorCommandMsg& out) {
  if (f.message != Message::SupervisorCommand) return false;
  out.command = static_cast<SupervisorCommand>(f.raw[0]);
  return true;
}
bool unpack(const DecodedFrame& f, RobotStateMsg& out) {
  if (f.message != Message::RobotStateX && f.message != Message::RobotStateY) return false;
  out.axis = f.message == Message::RobotStateX ? Axis::X : Axis::Y;
  out.com_position_m = f.value[0];
  out.com_velocity_mps = f.value[1];
  return true;
}
bool unpack(const DecodedFrame& f, SurfaceAccelMsg& out) {
  if (index(f.message) < index(Message::SurfaceAccel0) || index(f.message) > index(Message::SurfaceAccel3)) return false;
  out.sensor = static_cast<std::uint8_t>(index(f.message) - index(Message::SurfaceAccel0));
  out.accel_x_mps2 = f.value[0];
  out.accel_y_mps2 = f.value[1];
  return true;
}
bool unpack(const DecodedFrame& f, ZmpSetpointMsg& out) {
  if (f.message != Message::ZmpSetpoint) return false;
  out.x_m = f.value[0];
  out.y_m = f.value[1];
  out.hold = f.raw[2] != 0;
  out.stop = f.raw[3] != 0;
  return true;
}
bool unpack(const DecodedFrame& f, ControllerStatusMsg& out) {
  if (f.message != Message::ControllerStatus) return false;
  out.state = static_cast<LoopState>(f.raw[0]);
  out.fault_flags = static_cast<std::uint16_t>(f.raw[1]);
  out.latched = static_cast<std::uint8_t>(f.raw[2]);
  out.iterations = static_cast<std::uint32_t>(f.raw[3]);
  out.tick_time_us = static_cast<std::uint32_t>(f.raw[4]);
  return true;
}
bool unpack(const DecodedFrame& f, ControllerCountersMsg& out) {
  if (f.message != Message::ControllerCounters) return false;
  out.deadline_overruns = static_cast<std::uint32_t>(f.raw[0]);
  out.bound_violations = static_cast<std::uint32_t>(f.raw[1]);
  return true;
}
bool unpack(const DecodedFrame& f, SupervisorHeartbeatMsg& out) {
  if (f.message != Message::SupervisorHeartbeat) return false;
  out.enable_request = f.raw[0] != 0;
  return true;
}
bool unpack(const DecodedFrame& f, ControllerDiagnosticsMsg& out) {
  if (f.message != Message::ControllerDiagnostics) return false;
  out.page = static_cast<DiagnosticPage>(f.raw[0]);
  out.value = static_cast<std::uint64_t>(f.raw[1]);
  return true;
}

bool unpack(const DecodedFrame& f, FootstepPlanHeaderMsg& out) {
  if (f.message != Message::FootstepPlanHeader) return false;
  out.plan_id = static_cast<std::uint8_t>(f.raw[0]);
  out.step_count = static_cast<std::uint8_t>(f.raw[1]);
  out.first_index = static_cast<std::uint16_t>(f.raw[2]);
  out.start_time_s = f.value[3];
  return true;
}
bool unpack(const DecodedFrame& f, FootstepPlacementMsg& out) {
  if (f.message != Message::FootstepPlacement) return false;
  out.plan_id = static_cast<std::uint8_t>(f.raw[0]);
  out.step_number = static_cast<std::uint8_t>(f.raw[1]);
  out.left = f.raw[2] != 0;
  out.x_m = f.value[3];
  out.y_m = f.value[4];
  return true;
}
bool unpack(const DecodedFrame& f, FootstepTimingMsg& out) {
  if (f.message != Message::FootstepTiming) return false;
  out.plan_id = static_cast<std::uint8_t>(f.raw[0]);
  out.step_number = static_cast<std::uint8_t>(f.raw[1]);
  out.single_stance_s = f.value[2];
  out.double_stance_s = f.value[3];
  out.yaw_rad = f.value[4];
  out.end_of_plan = f.raw[5] != 0;
  return true;
}
bool unpack(const DecodedFrame& f, PlanStatusMsg& out) {
  if (f.message != Message::PlanStatus) return false;
  out.plan_id = static_cast<std::uint8_t>(f.raw[0]);
  out.answer = static_cast<std::uint8_t>(f.raw[1]);
  out.active_step = static_cast<std::uint16_t>(f.raw[2]);
  out.steps_left = static_cast<std::uint8_t>(f.raw[3]);
  out.walking = f.raw[4] != 0;
  out.plan_clock_s = f.value[5];
  return true;
}
bool unpack(const DecodedFrame& f, PlannerHeartbeatMsg& out) {
  if (f.message != Message::PlannerHeartbeat) return false;
  out.plan_id = static_cast<std::uint8_t>(f.raw[0]);
  return true;
}

}  // namespace cmpc::proto
