// The footstep plan assembler of plan_assembler.hpp. No heap, no exceptions.
#include "cmpc_hal/plan_assembler.hpp"

namespace cmpc::proto {

void PlanAssembler::reset() { *this = PlanAssembler{}; }

AssemblyStatus PlanAssembler::add(const DecodedFrame& f, AssembledPlan& out) {
  FootstepPlanHeaderMsg h;
  FootstepPlacementMsg p;
  FootstepTimingMsg t;
  const bool is_h = unpack(f, h), is_p = !is_h && unpack(f, p), is_t = !is_h && !is_p && unpack(f, t);
  if (!is_h && !is_p && !is_t) return AssemblyStatus::NotAPlanFrame;
  const std::uint8_t id = is_h ? h.plan_id : (is_p ? p.plan_id : t.plan_id);
  AssemblyStatus st = AssemblyStatus::Pending;
  if (active_ && id != plan_.plan_id) {
    reset();
    st = AssemblyStatus::Restarted;
  }
  if (!active_) {
    active_ = true;
    plan_.plan_id = id;
  }
  const bool ok = is_h ? take_header(h) : (is_p ? take_placement(p) : take_timing(t));
  if (!ok) {
    reset();
    return AssemblyStatus::Inconsistent;
  }
  if (!complete()) return st;
  out = plan_;
  reset();
  return AssemblyStatus::Complete;
}

bool PlanAssembler::take_header(const FootstepPlanHeaderMsg& h) {
  if (h.step_count > kMaxPlanSteps) return false;
  if (have_header_) {
    return h.step_count == plan_.count && h.first_index == plan_.first_index && h.start_time_s == plan_.start_time_s;
  }
  // Steps already held must lie inside the announced count, with the end marker on the last only.
  for (std::uint8_t i = 0; i < kMaxPlanSteps; ++i) {
    if (i >= h.step_count && (placed_[i] || timed_[i])) return false;
    if (timed_[i] && end_[i] != (i + 1 == h.step_count)) return false;
  }
  have_header_ = true;
  plan_.count = h.step_count;
  plan_.first_index = h.first_index;
  plan_.start_time_s = h.start_time_s;
  return true;
}

bool PlanAssembler::take_placement(const FootstepPlacementMsg& p) {
  if (p.step_number >= kMaxPlanSteps || (have_header_ && p.step_number >= plan_.count)) return false;
  AssembledStep& s = plan_.steps[p.step_number];
  if (placed_[p.step_number]) return s.left == p.left && s.x_m == p.x_m && s.y_m == p.y_m;
  placed_[p.step_number] = true;
  s.left = p.left;
  s.x_m = p.x_m;
  s.y_m = p.y_m;
  return true;
}

bool PlanAssembler::take_timing(const FootstepTimingMsg& t) {
  if (t.step_number >= kMaxPlanSteps || (have_header_ && t.step_number >= plan_.count)) return false;
  AssembledStep& s = plan_.steps[t.step_number];
  if (timed_[t.step_number]) {
    return s.single_stance_s == t.single_stance_s && s.double_stance_s == t.double_stance_s &&
           s.yaw_rad == t.yaw_rad && end_[t.step_number] == t.end_of_plan;
  }
  if (have_header_ && t.end_of_plan != (t.step_number + 1 == plan_.count)) return false;
  timed_[t.step_number] = true;
  end_[t.step_number] = t.end_of_plan;
  s.single_stance_s = t.single_stance_s;
  s.double_stance_s = t.double_stance_s;
  s.yaw_rad = t.yaw_rad;
  return true;
}

// Whole: the header, both frames of every step, the end marker on the last step only. A plan of
// no steps (a stop) is whole with its header alone.
bool PlanAssembler::complete() const {
  if (!have_header_) return false;
  for (std::uint8_t i = 0; i < plan_.count; ++i) {
    if (!placed_[i] || !timed_[i]) return false;
    if (end_[i] != (i + 1 == plan_.count)) return false;
  }
  return true;
}

}  // namespace cmpc::proto
