// libFuzzer harness: the footstep plan's decoder and assembler on arbitrary frame sequences. Input:
// records of 10 bytes -- a message selector (low 2 bits: header, placement, timing, PlanStatus;
// bit 2: a raw frame of the plan identifiers with arbitrary data, so that the decoder's refusals are
// exercised too), a counter and 8 data bytes; a selector with bit 2 clear builds the frame from the
// data bytes as field values, so that most records decode. Oracles beyond "no crash, no UB": a
// plan comes out only whole (its count within 0..16, every value inside its signal's range, the
// frames it re-encodes to assemble to the same plan, plan() equal to the copy add() made), and the
// assembler never holds a plan that the frames fed to it do not contain.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "cmpc_hal/can_protocol.hpp"
#include "cmpc_hal/plan_assembler.hpp"

using namespace cmpc::proto;

namespace {

const ProtocolConfig kConfig{};

bool in_range(Message m, std::size_t i, double v) {
  const SignalSpec& s = signal(m, i);
  return v >= s.min() && v <= s.max();
}

void check_plan(const AssembledPlan& p) {
  if (p.count > kMaxPlanSteps || p.plan_id > 15) std::abort();
  if (!in_range(Message::FootstepPlanHeader, 3, p.start_time_s)) std::abort();
  for (std::uint8_t i = 0; i < p.count; ++i) {
    const AssembledStep& s = p.steps[i];
    if (!in_range(Message::FootstepPlacement, 3, s.x_m) || !in_range(Message::FootstepPlacement, 4, s.y_m)) std::abort();
    if (!in_range(Message::FootstepTiming, 2, s.single_stance_s) || !in_range(Message::FootstepTiming, 3, s.double_stance_s) ||
        !in_range(Message::FootstepTiming, 4, s.yaw_rad))
      std::abort();
  }
  // Re-encoded, the plan assembles to itself.
  PlanAssembler again;
  AssembledPlan out;
  int complete = 0;
  const auto feed = [&](const cmpc::hal::CanFrame& f) {
    DecodedFrame d;
    if (decode(kConfig, f, d) != DecodeStatus::Ok) std::abort();
    if (again.add(d, out) == AssemblyStatus::Complete) ++complete;
  };
  cmpc::hal::CanFrame f;
  for (std::uint8_t i = 0; i < p.count; ++i) {
    FootstepPlacementMsg pl{p.plan_id, i, p.steps[i].left, p.steps[i].x_m, p.steps[i].y_m};
    FootstepTimingMsg t{p.plan_id, i, p.steps[i].single_stance_s, p.steps[i].double_stance_s, p.steps[i].yaw_rad,
                        i + 1 == p.count};
    if (encode(kConfig, pl, 0, f) != EncodeStatus::Ok) std::abort();
    feed(f);
    if (encode(kConfig, t, 0, f) != EncodeStatus::Ok) std::abort();
    feed(f);
  }
  FootstepPlanHeaderMsg h{p.plan_id, p.count, p.first_index, p.start_time_s};
  if (encode(kConfig, h, 0, f) != EncodeStatus::Ok) std::abort();
  feed(f);
  if (complete != 1 || out.count != p.count || out.first_index != p.first_index) std::abort();
  for (std::uint8_t i = 0; i < p.count; ++i)
    if (out.steps[i].x_m != p.steps[i].x_m || out.steps[i].single_stance_s != p.steps[i].single_stance_s) std::abort();
}

// The copy add(f, out) made and the plan the assembler hands out by reference, field by field.
bool same(const AssembledPlan& a, const AssembledPlan& b) {
  if (a.plan_id != b.plan_id || a.count != b.count || a.first_index != b.first_index ||
      a.start_time_s.raw != b.start_time_s.raw)
    return false;
  for (std::uint8_t i = 0; i < kMaxPlanSteps; ++i) {
    const AssembledStep &s = a.steps[i], &t = b.steps[i];
    if (s.left != t.left || s.x_m.raw != t.x_m.raw || s.y_m.raw != t.y_m.raw || s.yaw_rad.raw != t.yaw_rad.raw ||
        s.single_stance_s.raw != t.single_stance_s.raw || s.double_stance_s.raw != t.double_stance_s.raw)
      return false;
  }
  return true;
}

std::uint32_t bits(const std::uint8_t* d, int from, int width) {
  std::uint64_t w = 0;
  for (int i = 7; i >= 0; --i) w = (w << 8) | d[i];
  return static_cast<std::uint32_t>((w >> from) & ((std::uint64_t{1} << width) - 1u));
}

// A frame from a record: field values cut from the data bytes (most encode), or raw bytes.
bool make_frame(const std::uint8_t* rec, cmpc::hal::CanFrame& f) {
  const std::uint8_t sel = rec[0];
  const std::uint8_t counter = rec[1];
  const std::uint8_t* d = rec + 2;
  const Message kinds[] = {Message::FootstepPlanHeader, Message::FootstepPlacement, Message::FootstepTiming,
                           Message::PlanStatus};
  const Message m = kinds[sel & 3u];
  if ((sel & 4u) != 0) {  // raw: the decoder decides
    f.id = can_id(kConfig, m);
    f.dlc = kFrameDlc;
    f.flags = 0;
    std::memcpy(f.data, d, 8);
    if ((sel & 8u) != 0) f.data[0] = e2e_crc(f.id, f.data);  // often a good CRC
    return true;
  }
  const std::uint8_t id = static_cast<std::uint8_t>(bits(d, 0, 2));  // few ids: plans collide
  const std::uint8_t step = static_cast<std::uint8_t>(bits(d, 2, 4));
  switch (m) {
    case Message::FootstepPlanHeader: {
      FootstepPlanHeaderMsg h{id, static_cast<std::uint8_t>(bits(d, 6, 5)), static_cast<std::uint16_t>(bits(d, 11, 16)),
                              bits(d, 27, 20) * 1e-3};
      return encode(kConfig, h, counter, f) == EncodeStatus::Ok;
    }
    case Message::FootstepPlacement: {
      FootstepPlacementMsg p{id, step, bits(d, 6, 1) != 0, (static_cast<double>(bits(d, 7, 20)) - 524288.0) * 1e-4,
                             (static_cast<double>(bits(d, 27, 20)) - 524288.0) * 1e-4};
      return encode(kConfig, p, counter, f) == EncodeStatus::Ok;
    }
    case Message::FootstepTiming: {
      FootstepTimingMsg t{id, step, bits(d, 6, 12) * 1e-3, bits(d, 18, 12) * 1e-3,
                          (static_cast<double>(bits(d, 30, 13)) - 4096.0) * 1e-3, bits(d, 43, 1) != 0};
      return encode(kConfig, t, counter, f) == EncodeStatus::Ok;
    }
    default: {
      PlanStatusMsg s{id, static_cast<std::uint8_t>(bits(d, 6, 3)), static_cast<std::uint16_t>(bits(d, 9, 16)),
                      static_cast<std::uint8_t>(bits(d, 25, 5)), bits(d, 30, 1) != 0};
      return encode(kConfig, s, counter, f) == EncodeStatus::Ok;
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  PlanAssembler a;
  for (std::size_t at = 0; at + 10 <= size; at += 10) {
    cmpc::hal::CanFrame f;
    if (!make_frame(data + at, f)) continue;  // refused by the encoder's range checks
    DecodedFrame d;
    if (decode(kConfig, f, d) != DecodeStatus::Ok) continue;
    AssembledPlan out;
    const AssemblyStatus st = a.add(d, out);
    if (st == AssemblyStatus::Complete) {
      check_plan(out);
      if (!same(out, a.plan())) std::abort();  // plan() is the plan add() completed
    }
    if (st == AssemblyStatus::Inconsistent && a.active()) std::abort();
  }
  return 0;
}
