// The footstep plan's messages (FootstepPlanHeader, FootstepPlacement, FootstepTiming, PlanStatus)
// and the plan assembler: round trips at the wire's quanta (0.1 mm, 1 ms, 1 mrad), range checks,
// and plans assembled whole or not at all -- in any frame order, through loss, duplication,
// reordering and interleaved plans (a randomized run).
#include <cmath>
#include <cstdint>
#include <vector>

#include "cmpc_hal/can_protocol.hpp"
#include "cmpc_hal/plan_assembler.hpp"
#include "cmpc_tools/splitmix64.hpp"

#include <CppUTest/TestHarness.h>

using namespace cmpc::proto;
using cmpc::hal::CanFrame;

namespace {

const ProtocolConfig kConfig{};

DecodedFrame decoded(const CanFrame& f) {
  DecodedFrame d;
  CHECK(decode(kConfig, f, d) == DecodeStatus::Ok);
  return d;
}

template <typename Msg>
CanFrame frame_of(const Msg& m) {
  CanFrame f;
  CHECK(encode(kConfig, m, 0, f) == EncodeStatus::Ok);
  return f;
}

// A plan's frames: header first, then placement and timing per step.
std::vector<CanFrame> plan_frames(std::uint8_t id, std::uint16_t first, double start, int count, double x0 = 0.0) {
  std::vector<CanFrame> out;
  FootstepPlanHeaderMsg h;
  h.plan_id = id;
  h.step_count = static_cast<std::uint8_t>(count);
  h.first_index = first;
  h.start_time_s = start;
  out.push_back(frame_of(h));
  for (int i = 0; i < count; ++i) {
    FootstepPlacementMsg p;
    p.plan_id = id;
    p.step_number = static_cast<std::uint8_t>(i);
    p.left = i % 2 == 1;
    p.x_m = x0 + 0.05 * (i + 1);
    p.y_m = p.left ? 0.05 : -0.05;
    out.push_back(frame_of(p));
    FootstepTimingMsg t;
    t.plan_id = id;
    t.step_number = static_cast<std::uint8_t>(i);
    t.single_stance_s = 0.1;
    t.double_stance_s = 0.05;
    t.yaw_rad = 0.01 * i;
    t.end_of_plan = i + 1 == count;
    out.push_back(frame_of(t));
  }
  return out;
}

bool same_plan(const AssembledPlan& a, const AssembledPlan& b) {
  if (a.plan_id != b.plan_id || a.first_index != b.first_index || a.start_time_s != b.start_time_s || a.count != b.count)
    return false;
  for (int i = 0; i < a.count; ++i) {
    const AssembledStep &s = a.steps[i], &t = b.steps[i];
    if (s.left != t.left || s.x_m != t.x_m || s.y_m != t.y_m || s.yaw_rad != t.yaw_rad ||
        s.single_stance_s != t.single_stance_s || s.double_stance_s != t.double_stance_s)
      return false;
  }
  return true;
}

// Feeds frames; returns how many plans came out, the last in `out`.
int feed(PlanAssembler& a, const std::vector<CanFrame>& frames, AssembledPlan& out) {
  int complete = 0;
  for (const CanFrame& f : frames)
    if (a.add(decoded(f), out) == AssemblyStatus::Complete) ++complete;
  return complete;
}

}  // namespace

TEST_GROUP(FootstepPlanMessages){};

TEST(FootstepPlanMessages, RoundTripAtTheWireQuanta) {
  FootstepPlacementMsg p;
  p.plan_id = 9;
  p.step_number = 15;
  p.left = true;
  p.x_m = 12.34567;  // 0.1 mm quanta: 12.3457
  p.y_m = -52.4287;  // the limit
  FootstepPlacementMsg q;
  CHECK(unpack(decoded(frame_of(p)), q));
  LONGS_EQUAL(9, q.plan_id);
  LONGS_EQUAL(15, q.step_number);
  CHECK(q.left);
  DOUBLES_EQUAL(12.3457, q.x_m, 1e-9);
  DOUBLES_EQUAL(-52.4287, q.y_m, 1e-9);
  FootstepTimingMsg t;
  t.single_stance_s = 0.1234;  // 1 ms quanta
  t.double_stance_s = 4.095;
  t.yaw_rad = -3.142;
  t.end_of_plan = true;
  FootstepTimingMsg u;
  CHECK(unpack(decoded(frame_of(t)), u));
  DOUBLES_EQUAL(0.123, u.single_stance_s, 1e-12);
  DOUBLES_EQUAL(4.095, u.double_stance_s, 1e-12);
  DOUBLES_EQUAL(-3.142, u.yaw_rad, 1e-12);
  CHECK(u.end_of_plan);
  FootstepPlanHeaderMsg h;
  h.plan_id = 15;
  h.step_count = 16;
  h.first_index = 65535;
  h.start_time_s = 134217.727;  // the 27-bit limit at 1 ms
  FootstepPlanHeaderMsg g;
  CHECK(unpack(decoded(frame_of(h)), g));
  LONGS_EQUAL(16, g.step_count);
  LONGS_EQUAL(65535, g.first_index);
  DOUBLES_EQUAL(134217.727, g.start_time_s, 1e-9);
  PlanStatusMsg s;
  s.plan_id = 3;
  s.answer = 4;
  s.active_step = 1234;
  s.steps_left = 16;
  s.walking = true;
  s.plan_clock_s = 8388.607;  // the clock's last value before it wraps
  PlanStatusMsg r;
  CHECK(unpack(decoded(frame_of(s)), r));
  DOUBLES_EQUAL(8388.607, r.plan_clock_s, 1e-9);
  LONGS_EQUAL(4, r.answer);
  LONGS_EQUAL(1234, r.active_step);
  LONGS_EQUAL(16, r.steps_left);
  CHECK(r.walking);
  CHECK_FALSE(unpack(decoded(frame_of(s)), g));  // another message
  PlannerHeartbeatMsg hb;
  hb.plan_id = 15;
  PlannerHeartbeatMsg hr;
  CHECK(unpack(decoded(frame_of(hb)), hr));
  LONGS_EQUAL(15, hr.plan_id);
  CHECK_FALSE(unpack(decoded(frame_of(hb)), r));
}

TEST(FootstepPlanMessages, OutOfRangeValuesAreRefusedNotClamped) {
  CanFrame f;
  FootstepPlanHeaderMsg h;
  h.step_count = 17;
  CHECK(encode(kConfig, h, 0, f) == EncodeStatus::OutOfRange);
  h.step_count = 1;
  h.plan_id = 16;
  CHECK(encode(kConfig, h, 0, f) == EncodeStatus::OutOfRange);
  h.plan_id = 0;
  h.start_time_s = -0.001;
  CHECK(encode(kConfig, h, 0, f) == EncodeStatus::OutOfRange);
  FootstepPlacementMsg p;
  p.x_m = 52.43;
  CHECK(encode(kConfig, p, 0, f) == EncodeStatus::OutOfRange);
  p.x_m = std::nan("");
  CHECK(encode(kConfig, p, 0, f) == EncodeStatus::NotFinite);
  p.x_m = 0.0;
  p.step_number = 16;
  CHECK(encode(kConfig, p, 0, f) == EncodeStatus::OutOfRange);
  FootstepTimingMsg t;
  t.single_stance_s = 0.0;  // a single stance must last at least 1 ms
  CHECK(encode(kConfig, t, 0, f) == EncodeStatus::OutOfRange);
  t.single_stance_s = 0.1;
  t.yaw_rad = 3.2;
  CHECK(encode(kConfig, t, 0, f) == EncodeStatus::OutOfRange);
  PlanStatusMsg s;
  s.answer = 8;
  CHECK(encode(kConfig, s, 0, f) == EncodeStatus::OutOfRange);
  s.answer = kPlanAnswerNotWalking;
  CHECK(encode(kConfig, s, 0, f) == EncodeStatus::Ok);
  s.plan_clock_s = 8388.608;  // one past the clock's 23 bits at 1 ms: the sender wraps it
  CHECK(encode(kConfig, s, 0, f) == EncodeStatus::OutOfRange);
  s.plan_clock_s = -0.001;
  CHECK(encode(kConfig, s, 0, f) == EncodeStatus::OutOfRange);
}

TEST_GROUP(PlanAssembler){};

TEST(PlanAssembler, AWholePlanInAnyOrder) {
  const std::vector<CanFrame> frames = plan_frames(5, 40, 12.5, 4);
  PlanAssembler a;
  AssembledPlan in_order;
  LONGS_EQUAL(1, feed(a, frames, in_order));
  LONGS_EQUAL(5, in_order.plan_id);
  LONGS_EQUAL(40, in_order.first_index);
  DOUBLES_EQUAL(12.5, in_order.start_time_s, 0.0);
  LONGS_EQUAL(4, in_order.count);
  CHECK(in_order.steps[1].left);
  DOUBLES_EQUAL(0.10, in_order.steps[1].x_m, 1e-12);
  DOUBLES_EQUAL(0.03, in_order.steps[3].yaw_rad, 1e-12);
  // Reversed: the header last.
  AssembledPlan reversed;
  LONGS_EQUAL(1, feed(a, std::vector<CanFrame>(frames.rbegin(), frames.rend()), reversed));
  CHECK(same_plan(in_order, reversed));
  // A duplicated frame changes nothing.
  std::vector<CanFrame> dup = frames;
  dup.insert(dup.begin() + 2, frames[1]);
  AssembledPlan with_dup;
  LONGS_EQUAL(1, feed(a, dup, with_dup));
  CHECK(same_plan(in_order, with_dup));
  // A stop: a header of no steps is a whole plan.
  AssembledPlan stop;
  LONGS_EQUAL(1, feed(a, plan_frames(6, 44, 0.0, 0), stop));
  LONGS_EQUAL(0, stop.count);
}

TEST(PlanAssembler, NeverHalfAPlan) {
  const std::vector<CanFrame> frames = plan_frames(5, 40, 12.5, 4);
  AssembledPlan out;
  // Each frame missing in turn: nothing comes out.
  for (std::size_t skip = 0; skip < frames.size(); ++skip) {
    PlanAssembler a;
    std::vector<CanFrame> partial = frames;
    partial.erase(partial.begin() + static_cast<long>(skip));
    LONGS_EQUAL(0, feed(a, partial, out));
    CHECK(a.active());
  }
  // A new plan id drops the partial plan: the old one's remaining frames start a third assembly.
  PlanAssembler a;
  const std::vector<CanFrame> other = plan_frames(6, 40, 12.5, 1);
  CHECK(a.add(decoded(frames[0]), out) == AssemblyStatus::Pending);
  CHECK(a.add(decoded(frames[1]), out) == AssemblyStatus::Pending);
  CHECK(a.add(decoded(other[0]), out) == AssemblyStatus::Restarted);
  LONGS_EQUAL(0, feed(a, std::vector<CanFrame>(frames.begin() + 2, frames.end()), out));
}

TEST(PlanAssembler, ContradictionsDropThePlan) {
  AssembledPlan out;
  const std::vector<CanFrame> frames = plan_frames(5, 40, 12.5, 3);
  {  // The same step placed twice, differently.
    PlanAssembler a;
    CHECK(a.add(decoded(frames[1]), out) == AssemblyStatus::Pending);
    FootstepPlacementMsg p;
    CHECK(unpack(decoded(frames[1]), p));
    p.x_m += 0.001;
    CHECK(a.add(decoded(frame_of(p)), out) == AssemblyStatus::Inconsistent);
    CHECK_FALSE(a.active());
  }
  {  // A step number at or past the header's count.
    PlanAssembler a;
    const std::vector<CanFrame> longer = plan_frames(5, 40, 12.5, 4);
    CHECK(a.add(decoded(frames[0]), out) == AssemblyStatus::Pending);
    CHECK(a.add(decoded(longer[7]), out) == AssemblyStatus::Inconsistent);  // step 3's placement
  }
  {  // The end marker on a step that is not the last, seen before the header.
    PlanAssembler a;
    FootstepTimingMsg t;
    CHECK(unpack(decoded(frames[2]), t));  // step 0's timing
    t.end_of_plan = true;
    CHECK(a.add(decoded(frame_of(t)), out) == AssemblyStatus::Pending);
    CHECK(a.add(decoded(frames[0]), out) == AssemblyStatus::Inconsistent);
  }
  {  // A second header that disagrees.
    PlanAssembler a;
    CHECK(a.add(decoded(frames[0]), out) == AssemblyStatus::Pending);
    const std::vector<CanFrame> moved = plan_frames(5, 40, 12.6, 3);
    CHECK(a.add(decoded(moved[0]), out) == AssemblyStatus::Inconsistent);
  }
  PlanAssembler a;
  CHECK(a.add(decoded(frame_of(PlanStatusMsg{})), out) == AssemblyStatus::NotAPlanFrame);
}

// Random loss, duplication, reordering and interleaving of several plans' frames: whatever comes
// out is exactly one of the plans sent (never a mix, never a part), and a plan whose frames all
// arrived without another plan's frame among them always comes out.
TEST(PlanAssembler, RandomLossReorderAndInterleavingNeverGiveAPartOrAMix) {
  cmpc::tools::SplitMix64 r(18);
  int complete = 0, expected_complete = 0;
  for (int run = 0; run < 2000; ++run) {
    const int plans = r.integer(1, 3);
    std::vector<std::vector<CanFrame>> sent;
    std::vector<AssembledPlan> truth;
    PlanAssembler reference;
    for (int p = 0; p < plans; ++p) {
      const std::uint8_t id = static_cast<std::uint8_t>((run + p) % 16);
      sent.push_back(plan_frames(id, static_cast<std::uint16_t>(r.integer(0, 65535)), r.integer(0, 100000) * 1e-3,
                                 r.integer(0, kMaxPlanSteps), r.uniform(-1.0, 1.0)));
      AssembledPlan t;
      LONGS_EQUAL(1, feed(reference, sent.back(), t));
      truth.push_back(t);
    }
    // The wire: each plan's frames with loss, duplicates and local reordering; plans interleaved
    // at random points.
    std::vector<std::pair<int, CanFrame>> wire;
    std::vector<bool> intact(static_cast<std::size_t>(plans), true);
    for (int p = 0; p < plans; ++p) {
      for (const CanFrame& f : sent[static_cast<std::size_t>(p)]) {
        if (r.chance(0.05)) {
          intact[static_cast<std::size_t>(p)] = false;
          continue;
        }
        wire.emplace_back(p, f);
        if (r.chance(0.05)) wire.emplace_back(p, f);
      }
    }
    for (std::size_t i = 0; i + 1 < wire.size(); ++i)
      if (r.chance(0.2)) std::swap(wire[i], wire[i + 1]);
    // Which plans arrived with no other plan's frame between their first and last frame.
    for (int p = 0; p < plans; ++p) {
      int first = -1, last = -1;
      for (std::size_t i = 0; i < wire.size(); ++i)
        if (wire[i].first == p) {
          if (first < 0) first = static_cast<int>(i);
          last = static_cast<int>(i);
        }
      for (int i = first; i >= 0 && i <= last; ++i)
        if (wire[static_cast<std::size_t>(i)].first != p) intact[static_cast<std::size_t>(p)] = false;
      if (first < 0) intact[static_cast<std::size_t>(p)] = false;
      // Two plans with the same id back to back are one assembly: not counted as intact.
      if (p > 0 && truth[static_cast<std::size_t>(p)].plan_id == truth[static_cast<std::size_t>(p - 1)].plan_id)
        intact[static_cast<std::size_t>(p)] = false;
    }
    PlanAssembler a;
    std::vector<bool> came(static_cast<std::size_t>(plans), false);
    for (const auto& w : wire) {
      AssembledPlan out;
      if (a.add(decoded(w.second), out) != AssemblyStatus::Complete) continue;
      ++complete;
      bool known = false;
      for (int p = 0; p < plans; ++p)
        if (same_plan(out, truth[static_cast<std::size_t>(p)])) {
          known = true;
          came[static_cast<std::size_t>(p)] = true;
        }
      CHECK_TEXT(known, "a plan came out that was never sent whole");
    }
    for (int p = 0; p < plans; ++p) {
      if (!intact[static_cast<std::size_t>(p)]) continue;
      ++expected_complete;
      CHECK_TEXT(came[static_cast<std::size_t>(p)], "an intact plan did not come out");
    }
  }
  CHECK(expected_complete > 500);
  CHECK(complete >= expected_complete);
}

// The plan is read in place: add(f) alone, plan() from Complete until the next add, equal to the
// copy the two-argument add makes; the assembler keeps the plan in the wire's raw counts (16 B a
// step) and each field reads as the value the decoder produced, bit for bit.
TEST(PlanAssembler, ThePlanIsReadInPlaceInRawCountsThatReadAsTheDecodedValues) {
  CHECK(sizeof(AssembledStep) <= 16);
  CHECK(sizeof(PlanAssembler) <= 8 + sizeof(AssembledPlan) && sizeof(AssembledPlan) <= 8 + 16 * kMaxPlanSteps);
  cmpc::tools::SplitMix64 r(7);
  for (int run = 0; run < 200; ++run) {
    const int count = r.integer(0, kMaxPlanSteps);
    const std::vector<CanFrame> frames = plan_frames(static_cast<std::uint8_t>(run % 16),
                                                     static_cast<std::uint16_t>(r.integer(0, 65535)),
                                                     r.integer(0, 134217727) * 1e-3, count, r.uniform(-50.0, 50.0));
    PlanAssembler copying, in_place;
    AssembledPlan copy;
    int complete = 0;
    for (const CanFrame& f : frames) {
      const DecodedFrame d = decoded(f);
      const AssemblyStatus a = copying.add(d, copy), b = in_place.add(d);
      CHECK(a == b);
      if (b != AssemblyStatus::Complete) continue;
      ++complete;
      CHECK(same_plan(copy, in_place.plan()));
    }
    LONGS_EQUAL(1, complete);
    const AssembledPlan& p = in_place.plan();
    // Every field equals the decoded frame's value (the same double, not merely close).
    FootstepPlanHeaderMsg h;
    CHECK(unpack(decoded(frames[0]), h));
    CHECK(p.start_time_s == h.start_time_s);
    for (int i = 0; i < count; ++i) {
      FootstepPlacementMsg pl;
      FootstepTimingMsg t;
      CHECK(unpack(decoded(frames[static_cast<std::size_t>(1 + 2 * i)]), pl));
      CHECK(unpack(decoded(frames[static_cast<std::size_t>(2 + 2 * i)]), t));
      const AssembledStep& s = p.steps[i];
      CHECK(s.left == pl.left);
      CHECK(s.x_m == pl.x_m && s.y_m == pl.y_m);
      CHECK(s.single_stance_s == t.single_stance_s && s.double_stance_s == t.double_stance_s && s.yaw_rad == t.yaw_rad);
    }
    for (int i = count; i < kMaxPlanSteps; ++i) CHECK(p.steps[i].x_m.raw == 0 && p.steps[i].single_stance_s.raw == 0);
  }
  // A Complete plan stays readable until the next add; the assembler is empty again.
  PlanAssembler a;
  const std::vector<CanFrame> frames = plan_frames(3, 7, 1.5, 2);
  for (const CanFrame& f : frames) (void)a.add(decoded(f));
  CHECK_FALSE(a.active());
  LONGS_EQUAL(2, a.plan().count);
  DOUBLES_EQUAL(0.10, a.plan().steps[1].x_m, 1e-12);
  CHECK(a.add(decoded(plan_frames(4, 9, 2.0, 1)[1])) == AssemblyStatus::Pending);
  CHECK(a.active());
}
