// The table-driven codec at every signal's limits and one step beyond: the limits round-trip, one
// step beyond is rejected by the encoder (or held at the limit, for saturating counters) and, as
// raw bits on the wire, by the decoder. Frames that are not ours, of the wrong length, corrupted,
// with reserved bits set or carrying non-finite values are rejected, never clamped.
#include <cstdint>
#include <limits>

#include "cmpc_hal/can_protocol.hpp"

#include <CppUTest/TestHarness.h>

using namespace cmpc::proto;
using cmpc::hal::CanFrame;

namespace {

const ProtocolConfig kConfig{};

// A value inside the range for the signals not under test.
double nominal(const SignalSpec& s) { return s.raw_min <= 0 && s.raw_max >= 0 ? s.offset : s.min(); }

void nominal_values(Message m, double (&v)[kMaxSignalsPerMessage]) {
  for (std::size_t i = 0; i < spec(m).signal_count; ++i) v[i] = nominal(signal(m, i));
}

// An independent Intel-order packer: raw values straight to the wire, with a correct CRC.
CanFrame raw_frame(Message m, const std::int64_t* raw, std::uint8_t counter, std::uint64_t extra_bits = 0) {
  std::uint64_t word = static_cast<std::uint64_t>(counter) << 8;
  for (std::size_t i = 0; i < spec(m).signal_count; ++i) {
    const SignalSpec& s = signal(m, i);
    for (std::uint8_t b = 0; b < s.width; ++b) {
      if ((static_cast<std::uint64_t>(raw[i]) >> b) & 1u) word |= std::uint64_t{1} << (s.start_bit + b);
    }
  }
  word |= extra_bits;
  CanFrame f;
  f.id = can_id(kConfig, m);
  f.dlc = 8;
  for (int i = 0; i < 8; ++i) f.data[i] = static_cast<std::uint8_t>(word >> (8 * i));
  f.data[0] = e2e_crc(f.id, f.data);
  return f;
}

bool fits(const SignalSpec& s, std::int64_t raw) {
  const std::int64_t lo = s.is_signed ? -(std::int64_t{1} << (s.width - 1)) : 0;
  const std::int64_t hi = s.is_signed ? (std::int64_t{1} << (s.width - 1)) - 1 : (std::int64_t{1} << s.width) - 1;
  return raw >= lo && raw <= hi;
}

}  // namespace

TEST_GROUP(CodecLimits){};

TEST(CodecLimits, EverySignalRoundTripsAtItsLimitsAndRejectsOneStepBeyond) {
  std::size_t decoder_checks = 0;
  for (const MessageSpec& ms : kMessages) {
    for (std::size_t i = 0; i < ms.signal_count; ++i) {
      const SignalSpec& s = signal(ms.message, i);
      for (int side = 0; side < 2; ++side) {
        const std::int64_t limit_raw = side == 0 ? s.raw_min : s.raw_max;
        const double limit = side == 0 ? s.min() : s.max();
        double v[kMaxSignalsPerMessage];
        nominal_values(ms.message, v);
        v[i] = limit;
        CanFrame f;
        CHECK_EQUAL(static_cast<int>(EncodeStatus::Ok), static_cast<int>(encode(kConfig, ms.message, v, 5, f)));
        DecodedFrame d;
        CHECK_EQUAL(static_cast<int>(DecodeStatus::Ok), static_cast<int>(decode(kConfig, f, d)));
        CHECK(d.message == ms.message);
        CHECK_EQUAL(5, d.counter);
        CHECK_EQUAL(limit_raw, d.raw[i]);
        DOUBLES_EQUAL(limit, d.value[i], s.scale * 1e-6);

        // One step beyond, through the encoder.
        v[i] = limit + (side == 0 ? -s.scale : s.scale);
        const EncodeStatus beyond = encode(kConfig, ms.message, v, 5, f);
        if (s.saturates) {
          CHECK_EQUAL(static_cast<int>(EncodeStatus::Ok), static_cast<int>(beyond));
          CHECK_EQUAL(static_cast<int>(DecodeStatus::Ok), static_cast<int>(decode(kConfig, f, d)));
          CHECK_EQUAL(limit_raw, d.raw[i]);
        } else {
          CHECK_EQUAL(static_cast<int>(EncodeStatus::OutOfRange), static_cast<int>(beyond));
        }
        // Half a step beyond still rounds to the limit; far beyond is rejected without overflow.
        v[i] = limit + (side == 0 ? -0.49 : 0.49) * s.scale;
        CHECK_EQUAL(static_cast<int>(EncodeStatus::Ok), static_cast<int>(encode(kConfig, ms.message, v, 5, f)));
        v[i] = side == 0 ? -1e300 : 1e300;
        CHECK(encode(kConfig, ms.message, v, 5, f) == (s.saturates ? EncodeStatus::Ok : EncodeStatus::OutOfRange));

        // One step beyond, as raw bits on the wire (when the field can hold it).
        std::int64_t raw[kMaxSignalsPerMessage];
        for (std::size_t k = 0; k < ms.signal_count; ++k) {
          const SignalSpec& o = signal(ms.message, k);
          raw[k] = o.raw_min <= 0 && o.raw_max >= 0 ? 0 : o.raw_min;
        }
        raw[i] = limit_raw + (side == 0 ? -1 : 1);
        if (fits(s, raw[i])) {
          ++decoder_checks;
          CHECK_EQUAL(static_cast<int>(DecodeStatus::OutOfRange),
                      static_cast<int>(decode(kConfig, raw_frame(ms.message, raw, 1), d)));
        }
        raw[i] = limit_raw;
        CHECK_EQUAL(static_cast<int>(DecodeStatus::Ok), static_cast<int>(decode(kConfig, raw_frame(ms.message, raw, 1), d)));
        CHECK_EQUAL(limit_raw, d.raw[i]);
      }
    }
  }
  CHECK(decoder_checks >= 20);  // every bounded signal's wire check ran
}

TEST(CodecLimits, NonFiniteValuesAreRejected) {
  const double bad[] = {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                        -std::numeric_limits<double>::infinity()};
  for (const MessageSpec& ms : kMessages) {
    for (std::size_t i = 0; i < ms.signal_count; ++i) {
      for (double b : bad) {
        double v[kMaxSignalsPerMessage];
        nominal_values(ms.message, v);
        v[i] = b;
        CanFrame f;
        f.id = 0x7FF;
        CHECK_EQUAL(static_cast<int>(EncodeStatus::NotFinite), static_cast<int>(encode(kConfig, ms.message, v, 0, f)));
        CHECK_EQUAL(0x7FFu, f.id);  // left untouched
      }
    }
  }
}

TEST(CodecLimits, FramesThatAreNotOursAreRejected) {
  ZmpSetpointMsg zmp{0.25, -0.125};
  CanFrame good;
  CHECK(encode(kConfig, zmp, 3, good) == EncodeStatus::Ok);
  DecodedFrame d;
  CHECK(decode(kConfig, good, d) == DecodeStatus::Ok);

  for (std::uint8_t dlc = 0; dlc < 8; ++dlc) {
    CanFrame f = good;
    f.dlc = dlc;
    CHECK(decode(kConfig, f, d) == DecodeStatus::WrongDlc);
  }
  CanFrame f = good;
  f.dlc = 15;  // a malformed DLC from a careless backend
  CHECK(decode(kConfig, f, d) == DecodeStatus::WrongDlc);
  f = good;
  f.id = kConfig.base_id + 0x37;
  CHECK(decode(kConfig, f, d) == DecodeStatus::UnknownId);
  for (std::uint8_t flag : {std::uint8_t{CanFrame::kExtended}, std::uint8_t{CanFrame::kRemote},
                            std::uint8_t{CanFrame::kError}, std::uint8_t{0x10}, std::uint8_t{0x80}}) {
    f = good;
    f.flags = flag;
    CHECK(decode(kConfig, f, d) == DecodeStatus::NotData);
  }
  for (int byte = 0; byte < 8; ++byte) {
    f = good;
    f.data[byte] = static_cast<std::uint8_t>(f.data[byte] ^ 0x10);
    CHECK(decode(kConfig, f, d) == DecodeStatus::CrcMismatch);
  }
  // Same bytes under another base identifier: the folded-in identifier makes the CRC fail.
  ProtocolConfig other{0x200};
  f = good;
  f.id = can_id(other, Message::ZmpSetpoint);
  CHECK(decode(other, f, d) == DecodeStatus::CrcMismatch);
}

TEST(CodecLimits, ReservedBitsAreRejected) {
  const std::int64_t raw[] = {2};
  DecodedFrame d;
  CHECK(decode(kConfig, raw_frame(Message::SupervisorCommand, raw, 0), d) == DecodeStatus::Ok);
  for (int bit : {12, 15, 24, 40, 63}) {
    CHECK(decode(kConfig, raw_frame(Message::SupervisorCommand, raw, 0, std::uint64_t{1} << bit), d) ==
          DecodeStatus::ReservedBits);
  }
}

TEST(CodecLimits, BaseIdentifierIsConfigurableWithinElevenBits) {
  ProtocolConfig top{static_cast<std::uint16_t>(0x7FF - kMaxIdOffset)};
  CHECK(valid(top));
  CanFrame f;
  PlanStatusMsg status;  // the highest offset
  CHECK(encode(top, status, 0, f) == EncodeStatus::Ok);
  CHECK_EQUAL(0x7FFu, f.id);
  DecodedFrame d;
  CHECK(decode(top, f, d) == DecodeStatus::Ok);
  ProtocolConfig too_high{static_cast<std::uint16_t>(0x7FF - kMaxIdOffset + 1)};
  CHECK_FALSE(valid(too_high));
  CHECK(encode(too_high, status, 0, f) == EncodeStatus::BadConfig);
  CHECK(decode(too_high, f, d) == DecodeStatus::BadConfig);
}

TEST(CodecLimits, TypedMessagesRoundTrip) {
  CanFrame f;
  DecodedFrame d;
  RobotStateMsg state{Axis::Y, -12.345678, 0.987654};
  CHECK(encode(kConfig, state, 9, f) == EncodeStatus::Ok);
  CHECK_EQUAL(can_id(kConfig, Message::RobotStateY), f.id);
  CHECK(decode(kConfig, f, d) == DecodeStatus::Ok);
  RobotStateMsg state_back;
  CHECK(unpack(d, state_back));
  CHECK(state_back.axis == Axis::Y);
  DOUBLES_EQUAL(state.com_position_m, state_back.com_position_m, 0.5e-6);
  DOUBLES_EQUAL(state.com_velocity_mps, state_back.com_velocity_mps, 0.5e-6);
  ZmpSetpointMsg wrong;
  CHECK_FALSE(unpack(d, wrong));

  for (std::uint8_t sensor = 0; sensor < kAccelerometerCount; ++sensor) {
    SurfaceAccelMsg acc{sensor, 1.23456, -9.80665};
    CHECK(encode(kConfig, acc, 0, f) == EncodeStatus::Ok);
    CHECK(decode(kConfig, f, d) == DecodeStatus::Ok);
    SurfaceAccelMsg back;
    CHECK(unpack(d, back));
    CHECK_EQUAL(sensor, back.sensor);
    DOUBLES_EQUAL(acc.accel_x_mps2, back.accel_x_mps2, 0.5e-5);
    DOUBLES_EQUAL(acc.accel_y_mps2, back.accel_y_mps2, 0.5e-5);
  }
  SurfaceAccelMsg fifth{4, 0.0, 0.0};
  CHECK(encode(kConfig, fifth, 0, f) == EncodeStatus::BadMessage);

  ControllerStatusMsg status{LoopState::Holding, 0xA55A, 0x9, 10000, 2000000};
  CHECK(encode(kConfig, status, 1, f) == EncodeStatus::Ok);
  CHECK(decode(kConfig, f, d) == DecodeStatus::Ok);
  ControllerStatusMsg status_back;
  CHECK(unpack(d, status_back));
  CHECK(status_back.state == LoopState::Holding);
  CHECK_EQUAL(0xA55A, status_back.fault_flags);
  CHECK_EQUAL(0x9, status_back.latched);
  CHECK_EQUAL(4095u, status_back.iterations);      // saturated
  CHECK_EQUAL(65535u, status_back.tick_time_us);   // saturated
  status.state = static_cast<LoopState>(kLoopStateCount);
  CHECK(encode(kConfig, status, 1, f) == EncodeStatus::OutOfRange);

  ZmpSetpointMsg held{0.25, -0.125, true, false};
  CHECK(encode(kConfig, held, 5, f) == EncodeStatus::Ok);
  CHECK(decode(kConfig, f, d) == DecodeStatus::Ok);
  ZmpSetpointMsg held_back;
  CHECK(unpack(d, held_back));
  CHECK(held_back.hold);
  CHECK_FALSE(held_back.stop);
  DOUBLES_EQUAL(-0.125, held_back.y_m, 0.5e-6);

  SupervisorHeartbeatMsg hb{true};
  CHECK(encode(kConfig, hb, 7, f) == EncodeStatus::Ok);
  CHECK(decode(kConfig, f, d) == DecodeStatus::Ok);
  SupervisorHeartbeatMsg hb_back;
  CHECK(unpack(d, hb_back));
  CHECK(hb_back.enable_request);

  ControllerDiagnosticsMsg diag{DiagnosticPage::E2eWrongSequence, 0x1FFFFFFFFull};
  CHECK(encode(kConfig, diag, 0, f) == EncodeStatus::Ok);
  CHECK(decode(kConfig, f, d) == DecodeStatus::Ok);
  ControllerDiagnosticsMsg diag_back;
  CHECK(unpack(d, diag_back));
  CHECK(diag_back.page == DiagnosticPage::E2eWrongSequence);
  CHECK_EQUAL(0xFFFFFFFFull, diag_back.value);  // saturated
  diag.page = static_cast<DiagnosticPage>(kDiagnosticPageCount);
  CHECK(encode(kConfig, diag, 0, f) == EncodeStatus::BadMessage);

  SupervisorCommandMsg cmd{SupervisorCommand::ResetFaults};
  CHECK(encode(kConfig, cmd, 2, f) == EncodeStatus::Ok);
  CHECK(decode(kConfig, f, d) == DecodeStatus::Ok);
  SupervisorCommandMsg cmd_back;
  CHECK(unpack(d, cmd_back));
  CHECK(cmd_back.command == SupervisorCommand::ResetFaults);
  cmd.command = static_cast<SupervisorCommand>(0);
  CHECK(encode(kConfig, cmd, 2, f) == EncodeStatus::OutOfRange);
  cmd.command = static_cast<SupervisorCommand>(1);  // the old one-off Enable: the heartbeat's now
  CHECK(encode(kConfig, cmd, 2, f) == EncodeStatus::OutOfRange);
}

TEST(CodecLimits, ResolutionMeetsTheRequirement) {
  // positions 1 um or finer, velocities 1 um/s, accelerations 1e-4 m/s^2, ranges of tens of metres
  // (the ZMP setpoint's +-16 m, the COM's +-32 m); a footstep's position 0.1 mm or finer over
  // +-50 m (issue 18), its durations 1 ms or finer
  for (const SignalSpec& s : kSignals) {
    const char* u = s.unit;
    const bool foot = s.name[0] == 'F' && s.name[1] == 'o' && s.name[2] == 'o' && s.name[3] == 't';
    if (foot && u[0] == 'm' && u[1] == '\0') {
      CHECK(s.scale <= 1e-4);
      CHECK(s.max() >= 50.0 && s.min() <= -50.0);
      continue;
    }
    if (u[0] == 's' && u[1] == '\0') CHECK(s.scale <= 1e-3);
    if (u[0] == 'm' && u[1] == '\0') {
      CHECK(s.scale <= 1e-6);
      CHECK(s.max() >= 16.0 && s.min() <= -16.0);
    }
    if (u[0] == 'm' && u[1] == '/' && u[2] == 's' && u[3] == '\0') CHECK(s.scale <= 1e-6);
    if (u[0] == 'm' && u[1] == '/' && u[2] == 's' && u[3] == '^') CHECK(s.scale <= 1e-4);
  }
}
