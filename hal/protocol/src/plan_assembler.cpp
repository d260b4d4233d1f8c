// The footstep plan assembler of plan_assembler.hpp. No heap, no exceptions.
#include "cmpc_hal/plan_assembler.hpp"

namespace cmpc::proto {

namespace {

// The table's signal order (can_protocol.hpp): header PlanId, StepCount, FirstIndex, StartTime;
// placement PlanId, StepNumber, Foot, FootX, FootY; timing PlanId, StepNumber, SingleStance,
// DoubleStance, FootYaw, EndOfPlan. A decoded frame's raw values are inside their ranges.
constexpr std::size_t kPlanIdSignal = 0, kStepSignal = 1;

bool is_plan_frame(Message m) {
  return m == Message::FootstepPlanHeader || m == Message::FootstepPlacement || m == Message::FootstepTiming;
}
std::uint8_t raw8(const DecodedFrame& f, std::size_t i) { return static_cast<std::uint8_t>(f.raw[i]); }

}  // namespace

// Field by field: no temporary assembler (or plan) on the caller's stack.
void PlanAssembler::reset() {
  placed_ = timed_ = end_ = 0;
  active_ = false;
  have_header_ = false;
}

AssemblyStatus PlanAssembler::add(const DecodedFrame& f) {
  if (!is_plan_frame(f.message)) return AssemblyStatus::NotAPlanFrame;
  const std::uint8_t id = raw8(f, kPlanIdSignal);
  AssemblyStatus st = AssemblyStatus::Pending;
  if (active_ && id != plan_.plan_id) {
    reset();
    st = AssemblyStatus::Restarted;
  }
  if (!active_) {
    active_ = true;
    plan_ = AssembledPlan{};  // the steps past the new plan's count read zero, as a fresh plan's
    plan_.plan_id = id;
  }
  const bool ok = f.message == Message::FootstepPlanHeader  ? take_header(f)
                  : f.message == Message::FootstepPlacement ? take_placement(f)
                                                            : take_timing(f);
  if (!ok) {
    reset();
    return AssemblyStatus::Inconsistent;
  }
  if (!complete()) return st;
  reset();  // plan_ stays: plan() reads it until the next add
  return AssemblyStatus::Complete;
}

AssemblyStatus PlanAssembler::add(const DecodedFrame& f, AssembledPlan& out) {
  const AssemblyStatus st = add(f);
  if (st == AssemblyStatus::Complete) out = plan_;
  return st;
}

bool PlanAssembler::take_header(const DecodedFrame& f) {
  const std::uint8_t count = raw8(f, 1);
  const auto first = static_cast<std::uint16_t>(f.raw[2]);
  const auto start = static_cast<std::uint32_t>(f.raw[3]);
  if (count > kMaxPlanSteps) return false;
  if (have_header_) return count == plan_.count && first == plan_.first_index && start == plan_.start_time_s.raw;
  // Steps already held must lie inside the announced count, with the end marker on the last only.
  for (std::uint8_t i = 0; i < kMaxPlanSteps; ++i) {
    if (i >= count && (has(placed_, i) || has(timed_, i))) return false;
    if (has(timed_, i) && has(end_, i) != (i + 1 == count)) return false;
  }
  have_header_ = true;
  plan_.count = count;
  plan_.first_index = first;
  plan_.start_time_s.raw = start;
  return true;
}

bool PlanAssembler::take_placement(const DecodedFrame& f) {
  const std::uint8_t n = raw8(f, kStepSignal);
  if (n >= kMaxPlanSteps || (have_header_ && n >= plan_.count)) return false;
  const bool left = f.raw[2] != 0;
  const auto x = static_cast<std::int32_t>(f.raw[3]), y = static_cast<std::int32_t>(f.raw[4]);
  AssembledStep& s = plan_.steps[n];
  if (has(placed_, n)) return s.left == left && s.x_m.raw == x && s.y_m.raw == y;
  placed_ = static_cast<std::uint16_t>(placed_ | (1u << n));
  s.left = left;
  s.x_m.raw = x;
  s.y_m.raw = y;
  return true;
}

bool PlanAssembler::take_timing(const DecodedFrame& f) {
  const std::uint8_t n = raw8(f, kStepSignal);
  if (n >= kMaxPlanSteps || (have_header_ && n >= plan_.count)) return false;
  const auto ss = static_cast<std::uint16_t>(f.raw[2]), ds = static_cast<std::uint16_t>(f.raw[3]);
  const auto yaw = static_cast<std::int16_t>(f.raw[4]);
  const bool end = f.raw[5] != 0;
  AssembledStep& s = plan_.steps[n];
  if (has(timed_, n)) {
    return s.single_stance_s.raw == ss && s.double_stance_s.raw == ds && s.yaw_rad.raw == yaw && has(end_, n) == end;
  }
  if (have_header_ && end != (n + 1 == plan_.count)) return false;
  timed_ = static_cast<std::uint16_t>(timed_ | (1u << n));
  if (end) end_ = static_cast<std::uint16_t>(end_ | (1u << n));
  s.single_stance_s.raw = ss;
  s.double_stance_s.raw = ds;
  s.yaw_rad.raw = yaw;
  return true;
}

// Whole: the header, both frames of every step, the end marker on the last step only. A plan of
// no steps (a stop) is whole with its header alone.
bool PlanAssembler::complete() const {
  if (!have_header_) return false;
  for (std::uint8_t i = 0; i < plan_.count; ++i) {
    if (!has(placed_, i) || !has(timed_, i)) return false;
    if (has(end_, i) != (i + 1 == plan_.count)) return false;
  }
  return true;
}

}  // namespace cmpc::proto
