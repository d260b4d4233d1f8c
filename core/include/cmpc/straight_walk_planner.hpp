// Section 5's straight walk as a planner that fills the footstep queue (contract section 12): the
// steps a horizon [t_from, t_to] sees, with the offsets and positions computed exactly as
// ZmpRegionPlan computes them, so that the queue's regions equal the plan's bit for bit.
#pragma once
#include "cmpc/footstep_queue.hpp"
#include "cmpc/zmp_region_plan.hpp"

namespace cmpc {

// The straight walk's next step to queue (s >= 1), as a queue entry and its offset from T_init.
template <typename T>
Footstep<T> straight_walk_step(const ZmpRegionPlan<T>& plan, int s, T& offset) {
  const GaitParams<T>& g = plan.gait();
  Footstep<T> step;
  step.index = s;
  step.foot = plan.swing_foot(s);
  step.box = FootBox<T>{plan.landing(s, Axis::X), plan.landing(s, Axis::Y), g.d_x / T(2), g.d_y / T(2)};
  step.t_ss = g.T_ss;
  step.t_ds = g.T_ds;
  offset = T(s - 1) * plan.step_period();  // section 5's product, not a running sum
  return step;
}

// The straight walk's feet before step 1 (its stance foot at landing(0), its swing foot at the
// swing start), as [left, right]: where a planner's robot stands before its first plan.
template <typename T>
void straight_walk_feet(const ZmpRegionPlan<T>& plan, FootBox<T>& left, FootBox<T>& right) {
  const GaitParams<T>& g = plan.gait();
  const T hx = g.d_x / T(2), hy = g.d_y / T(2);
  const FootBox<T> stance{plan.landing(0, Axis::X), plan.landing(0, Axis::Y), hx, hy};
  const FootBox<T> swing{plan.first_swing_start(Axis::X), plan.first_swing_start(Axis::Y), hx, hy};
  const bool swing_left = plan.swing_foot(1) == Foot::Left;
  left = swing_left ? swing : stance;
  right = swing_left ? stance : swing;
}

// Fills `q` with the straight walk's feet and steps covering [t_from, t_to]; `next` (when given)
// gets the number of the first step not queued. False when `q` cannot hold them (at most
// floor((t_to - t_from) / (T_ss + T_ds)) + 3 steps) or the plan is not configured.
template <typename T, int Capacity>
[[nodiscard]] bool fill_straight_walk(const ZmpRegionPlan<T>& plan, T t_from, T t_to,
                                      FootstepQueue<T, Capacity>& q, int* next = nullptr) {
  if (!plan.configured()) return false;
  const GaitParams<T>& g = plan.gait();
  const T hx = g.d_x / T(2), hy = g.d_y / T(2);
  const GaitPhase<T> p = plan.phase(t_from);
  const int current = p.phase == StancePhase::InitialDouble ? 1
                      : p.phase == StancePhase::Final      ? g.steps + 1
                                                           : p.step;
  // One step earlier than the one under way, so that a phase boundary decided an ulp apart by
  // the plan and the queue still finds its step.
  const int first = current - 1 < 1 ? 1 : current - 1;
  const auto at = [&](int s) {  // the box of the foot that lands at the end of step s
    return FootBox<T>{plan.landing(s, Axis::X), plan.landing(s, Axis::Y), hx, hy};
  };
  // Before step `first`: its stance foot landed at first - 1, its swing foot at first - 2 (or
  // stands beside the stance foot at the start).
  const FootBox<T> stance = at(first - 1);
  const FootBox<T> swing = first == 1 ? FootBox<T>{plan.first_swing_start(Axis::X),
                                                   plan.first_swing_start(Axis::Y), hx, hy}
                                      : at(first - 2);
  const bool swing_left = plan.swing_foot(first) == Foot::Left;
  if (q.place_feet(swing_left ? swing : stance, swing_left ? stance : swing) != Status::Ok) return false;
  q.set_next_index(first);
  q.set_anchor(g.T_init);
  q.set_standing_bounding_box(true);  // section 5's hull
  if (first == 1 && g.init_region == InitRegion::Moving) q.set_standing_shift(T(0));
  int s = first;
  for (; g.plan_end == PlanEnd::Continue || s <= g.steps; ++s) {
    T offset = T(0);
    const Footstep<T> step = straight_walk_step(plan, s, offset);
    if (!q.push(step, offset)) return false;
    if (g.T_init + offset > t_to) {  // the first step after the window: its start is covered
      ++s;
      break;
    }
  }
  if (next != nullptr) *next = s;
  return true;
}

// The sliding window: before the region at t is asked, make sure a step follows the one under way
// at t (pushing the walk's next steps; when the window is full, dropping its first step, which
// lies three steps behind the last begun one: T_ss > 0, so it has ended). `next` is the number of
// the next step to queue. Bounded: one push per step that begins by t.
template <typename T, int Capacity>
[[nodiscard]] bool top_up_straight_walk(const ZmpRegionPlan<T>& plan, T t, FootstepQueue<T, Capacity>& q,
                                        int& next, int& hint) {
  static_assert(Capacity >= 4, "the window holds a finished step, the current one and the next");
  const GaitParams<T>& g = plan.gait();
  while (q.last_has_begun(t) && (g.plan_end == PlanEnd::Continue || next <= g.steps)) {
    if (q.full()) {
      q.drop_front(1);
      --hint;
    }
    T offset = T(0);
    const Footstep<T> step = straight_walk_step(plan, next, offset);
    if (!q.push(step, offset)) return false;
    ++next;
  }
  if (hint < 0) hint = 0;
  return true;
}

}  // namespace cmpc
