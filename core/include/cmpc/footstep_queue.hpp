// The footstep queue and the ZMP admissible region it implies (contract section 12): the stance
// feet, a fixed-capacity queue of the steps a planner sent, the re-plan rules, and the region at
// any time t. Fixed memory (Capacity steps), no allocation, every operation O(Capacity).
#pragma once
#include <cmath>
#include <cstdint>
#include <limits>

#include "cmpc/numeric.hpp"
#include "cmpc/status.hpp"
#include "cmpc/zmp_region_plan.hpp"

namespace cmpc {

// Steps a planner's queue holds: a whole horizon's at the paper's 0.15 s steps up to T_c ~ 2 s
// (floor(T_c / step period) + 3 with the step before the one under way). The controllers' own
// straight walk slides a 4-step window instead (mpc_formulation.hpp), whatever T_c.
inline constexpr int kFootstepCapacity = 16;

// An axis-aligned foot box in S: centre and half sizes, m.
template <typename T>
struct FootBox {
  T x = T(0), y = T(0);
  T hx = T(0), hy = T(0);
  T centre(Axis a) const { return a == Axis::X ? x : y; }
  T half(Axis a) const { return a == Axis::X ? hx : hy; }
};

// A foot of half sizes (hx, hy) turned by yaw (rad) about the vertical, centred at (x, y): the
// largest axis-aligned box of its proportions that fits inside it (contract section 12), so the
// region never leaves the sole. Equal to the unturned box at yaw = 0.
template <typename T>
FootBox<T> turned_foot_box(T x, T y, T hx, T hy, T yaw) {
  const T c = std::fabs(std::cos(yaw)), s = std::fabs(std::sin(yaw));
  const T lx = hx / (hx * c + hy * s), ly = hy / (hx * s + hy * c);
  const T lambda = lx < ly ? lx : ly;
  const T l = lambda > T(1) ? T(1) : lambda;  // 1 up to rounding at yaw = 0
  return FootBox<T>{x, y, hx * l, hy * l};
}

// One step: the swing foot lands at `box` after a single stance of t_ss on the other foot, then a
// double stance of t_ds follows.
template <typename T>
struct Footstep {
  std::int32_t index = 0;   // consecutive along a plan
  Foot foot = Foot::Right;  // the swing foot
  FootBox<T> box{};         // where it lands, S
  T t_ss = T(0);            // s, > 0
  T t_ds = T(0);            // s, >= 0
};

// A (re-)plan as the planner sends it, assembled whole before it reaches the queue. The queue reads
// a plan through `complete`, `count`, `first_index`, `start_time`, kCapacity and step(i), so a
// caller may hand it any type with those (a view that converts a wire format on the fly, with no
// copy of the steps).
template <typename T, int Capacity = kFootstepCapacity>
struct FootstepPlan {
  static constexpr int kCapacity = Capacity;
  Footstep<T> step(int i) const { return steps[i]; }

  std::uint32_t plan_id = 0;
  std::int32_t first_index = 0;  // r: replaces queued steps r, r + 1, ... (drops all after)
  T start_time = T(0);           // t_r: start of steps[0]'s single stance, controller time, s
  int count = 0;                 // steps[0 .. count), 0 = stop after step r - 1
  bool complete = false;         // end-of-plan marker seen and no step missing
  Footstep<T> steps[Capacity]{};
};

// The re-plan's answer. The numeric values are fixed: they travel in the PlanStatus message.
enum class PlanStatus : std::uint8_t {
  Accepted = 0,
  InSingleStance = 1,  // a step to be replaced has started (its foot swings or has landed)
  Late = 2,            // the first new step's start is in the past
  Inconsistent = 3,    // incomplete, indices, ranges, durations, sizes, or a timing gap
  Infeasible = 4,      // the next tick's closed-form check fails on the new plan (section 8)
  Full = 5,            // more steps than the queue holds
};

constexpr const char* to_string(PlanStatus s) {
  switch (s) {
    case PlanStatus::Accepted: return "accepted";
    case PlanStatus::InSingleStance: return "in_single_stance";
    case PlanStatus::Late: return "late";
    case PlanStatus::Inconsistent: return "inconsistent";
    case PlanStatus::Infeasible: return "infeasible";
    case PlanStatus::Full: return "full";
  }
  return "unknown";
}

// Where the queue is at time t.
enum class QueuePhase : std::uint8_t { Standing, Single, Double, Ended };
template <typename T>
struct QueueLocation {
  QueuePhase phase = QueuePhase::Standing;
  int slot = 0;          // queue slot of the step under way (Single, Double)
  T fraction = T(0);     // progress of a double stance, or of the standing shift (0..1)
};

template <typename T, int Capacity = kFootstepCapacity>
class FootstepQueue {
  static_assert(Capacity >= 1, "the queue holds at least one step");

 public:
  static constexpr int kCapacity = Capacity;
  static constexpr T kJoinTolerance = T(1e-6);  // s: a plan's start against the previous step's end
  // The join test's tolerance at time t: 1e-6 s, or 8 ulps of t where the type resolves times more
  // coarsely (float past 8 s: a plan clock of 100 s in float has 7.6e-6 s steps).
  static T join_tolerance(T t) {
    const T ulps = T(8) * std::numeric_limits<T>::epsilon() * (T(1) + std::fabs(t));
    return ulps > kJoinTolerance ? ulps : kJoinTolerance;
  }

  // Standing on two feet, nothing queued; the next step may start at any time.
  [[nodiscard]] Status place_feet(const FootBox<T>& left, const FootBox<T>& right) {
    if (!valid(left) || !valid(right)) return Status::InvalidGait;
    feet_[index_of(Foot::Left)] = left;
    feet_[index_of(Foot::Right)] = right;
    count_ = 0;
    t0_ = T(0);
    shift_ = false;
    return Status::Ok;
  }
  // The index the next appended step gets when the queue is empty.
  void set_next_index(std::int32_t i) { head_ = i; }

  // Planner side (the straight walk): the anchor t_0 and steps with their offsets from it, as
  // contract section 12 computes them. push() fails (false) when full or the step is invalid.
  void set_anchor(T t0) { t0_ = t0; }
  bool push(const Footstep<T>& s, T offset) {
    if (count_ >= Capacity || !valid(s) || !is_finite(offset)) return false;
    if (count_ == 0) head_ = s.index;
    steps_[count_] = s;
    offset_[count_] = offset;
    ++count_;
    return true;
  }
  // Section 5's `moving` initial region: before the first step a foot-sized box moves from the
  // feet's midpoint (at t = begin) to the first stance foot (at the first step's start).
  void set_standing_shift(T begin) {
    shift_ = true;
    shift_begin_ = begin;
  }
  // Section 5's standing region, the bounding box of both feet, instead of the default box inside
  // them (they differ when the feet are staggered: the bounding box's corners are off the feet).
  void set_standing_bounding_box(bool on) { bounding_ = on; }

  // Re-plan at t_now (contract section 12): accepted whole, or refused whole with the reason and
  // the queue untouched. Infeasible is not decided here (the controllers' closed form decides it).
  template <typename Plan>
  [[nodiscard]] PlanStatus replan(const Plan& p, T now) {
    const PlanStatus form = check_form(p, now);
    if (form != PlanStatus::Accepted) return form;
    const int keep = static_cast<int>(p.first_index - head_);
    if (keep + p.count > Capacity) return PlanStatus::Full;
    if (keep < count_ && started(now, keep)) return PlanStatus::InSingleStance;
    if (p.count > 0 && p.start_time < now - join_tolerance(now)) return PlanStatus::Late;
    if (keep > 0 && p.count > 0 && !(std::fabs(p.start_time - end_of(keep - 1)) <= join_tolerance(p.start_time)))
      return PlanStatus::Inconsistent;
    // Accepted: keep steps [0, keep), then the plan's.
    if (keep == 0) {
      t0_ = p.start_time;
      shift_ = false;
    }
    T offset = keep == 0 ? T(0) : end_offset(keep - 1);
    count_ = keep;
    if (count_ == 0) head_ = p.first_index;
    for (int i = 0; i < p.count; ++i) {
      steps_[count_] = p.step(i);
      offset_[count_] = offset;
      offset += steps_[count_].t_ss + steps_[count_].t_ds;
      ++count_;
    }
    return PlanStatus::Accepted;
  }

  // Drops every step whose double stance has ended by t_now; its foot becomes a stance foot.
  void advance(T now) {
    int done = 0;
    while (done < count_ && ended(now, done)) ++done;
    drop_front(done);
  }
  // Drops the first `done` steps (their feet become stance feet); the planner's sliding window
  // does this when it knows they lie behind the times it still asks about.
  void drop_front(int done) {
    if (done > count_) done = count_;
    if (done <= 0) return;
    for (int i = 0; i < done; ++i) feet_[index_of(steps_[i].foot)] = steps_[i].box;
    for (int i = done; i < count_; ++i) {
      steps_[i - done] = steps_[i];
      offset_[i - done] = offset_[i];
    }
    count_ -= done;
    head_ += done;
    if (count_ == 0) {
      t0_ = T(0);
      shift_ = false;
    }
  }

  // Where the queue is at t. `hint` (a slot, from a previous call at an earlier or equal time)
  // makes a sweep over increasing times O(Capacity + calls) in all.
  QueueLocation<T> locate(T t, int& hint) const {
    QueueLocation<T> l;
    if (count_ == 0) {
      l.phase = QueuePhase::Ended;
      return l;
    }
    const T tol = phase_tolerance<T>();
    const T s0 = t0_ + offset_[0];
    if (t < s0 * (T(1) - tol) - tol) {  // section 5's initial-stance test
      const T len = s0 - shift_begin_;
      const T f = len > T(0) ? (t - shift_begin_) / len : T(1);
      l.fraction = f < T(0) ? T(0) : (f > T(1) ? T(1) : f);
      return l;
    }
    const T since = t - t0_;
    int j = hint < 0 ? 0 : (hint >= count_ ? count_ - 1 : hint);
    while (j > 0 && !has_begun(since, offset_[j])) --j;
    while (j + 1 < count_ && has_begun(since, offset_[j + 1])) ++j;
    hint = j;
    if (j == count_ - 1 && has_begun(since, end_offset(j))) {
      l.phase = QueuePhase::Ended;
      return l;
    }
    l.slot = j;
    const Footstep<T>& s = steps_[j];
    const T in_step = since - offset_[j];
    if (s.t_ds <= T(0) || in_step < s.t_ss - tol * (T(1) + s.t_ss)) {
      l.phase = QueuePhase::Single;
      return l;
    }
    l.phase = QueuePhase::Double;
    const T f = (in_step - s.t_ss) / s.t_ds;
    l.fraction = f < T(0) ? T(0) : (f > T(1) ? T(1) : f);
    return l;
  }

  Interval<T> region(T t, Axis a) const {
    int hint = 0;
    return region(t, a, hint);
  }
  Interval<T> region(T t, Axis a, int& hint) const { return region_at(locate(t, hint), a); }

  Interval<T> region_at(const QueueLocation<T>& l, Axis a) const {
    switch (l.phase) {
      case QueuePhase::Standing: {
        const FootBox<T>& stance = stance_box(0);
        const FootBox<T>& swing = feet_[index_of(steps_[0].foot)];
        if (!shift_) return standing(stance, swing, a);
        // Section 5's `moving`: from the midpoint to the stance foot (equal halves stay exact).
        const T mid = (stance.centre(a) + swing.centre(a)) / T(2);
        const T hmid = (stance.half(a) + swing.half(a)) / T(2);
        return box(mid + (stance.centre(a) - mid) * l.fraction,
                   hmid + (stance.half(a) - hmid) * l.fraction);
      }
      case QueuePhase::Single: {
        const FootBox<T>& f = stance_box(l.slot);
        return box(f.centre(a), f.half(a));
      }
      case QueuePhase::Double: {
        const FootBox<T>& f = stance_box(l.slot);
        const FootBox<T>& g = steps_[l.slot].box;
        return box(f.centre(a) + (g.centre(a) - f.centre(a)) * l.fraction,
                   f.half(a) + (g.half(a) - f.half(a)) * l.fraction);
      }
      case QueuePhase::Ended: break;
    }
    // Past the last step: double support on the last two feet.
    if (count_ == 0) return standing(feet_[0], feet_[1], a);
    const Footstep<T>& last = steps_[count_ - 1];
    return standing(last.box, stance_box(count_ - 1), a);
  }

  // The foot the robot stands on during slot j's single stance: the other foot's latest box.
  const FootBox<T>& stance_box(int slot) const {
    const Foot stance = other(steps_[slot].foot);
    for (int i = slot - 1; i >= 0; --i)
      if (steps_[i].foot == stance) return steps_[i].box;
    return feet_[index_of(stance)];
  }

  // The standing box on feet p and q (the rule above: inside both feet, or section 5's bounding
  // box when set_standing_bounding_box is on); a safe stop's support in double stance.
  Interval<T> two_feet_box(const FootBox<T>& p, const FootBox<T>& q, Axis a) const { return standing(p, q, a); }

  int count() const { return count_; }
  bool full() const { return count_ >= Capacity; }
  // Has the last queued step's single stance begun at t (the queue has no step after the current)?
  bool last_has_begun(T t) const { return count_ > 0 && has_begun(t - t0_, offset_[count_ - 1]); }
  std::int32_t head_index() const { return head_; }  // index of slot 0 (or the next step)
  const Footstep<T>& step(int slot) const { return steps_[slot]; }
  T start_of(int slot) const { return t0_ + offset_[slot]; }  // its single stance begins, s
  T end_of(int slot) const { return t0_ + end_offset(slot); }  // its double stance ends, s
  const FootBox<T>& foot(Foot f) const { return feet_[index_of(f)]; }  // before slot 0
  // Slot of the step under way at t (single or double stance), or -1.
  int active_slot(T t) const {
    int hint = 0;
    const QueueLocation<T> l = locate(t, hint);
    return l.phase == QueuePhase::Single || l.phase == QueuePhase::Double ? l.slot : -1;
  }

 private:
  static int index_of(Foot f) { return f == Foot::Left ? 0 : 1; }
  static Foot other(Foot f) { return f == Foot::Right ? Foot::Left : Foot::Right; }
  static bool valid(const FootBox<T>& b) {
    return is_finite(b.x) && is_finite(b.y) && is_finite(b.hx) && is_finite(b.hy) && b.hx > T(0) &&
           b.hy > T(0);
  }
  static bool valid(const Footstep<T>& s) {
    return (s.foot == Foot::Left || s.foot == Foot::Right) && valid(s.box) && is_finite(s.t_ss) &&
           is_finite(s.t_ds) && s.t_ss > T(0) && s.t_ds >= T(0);
  }
  static Interval<T> box(T c, T h) { return Interval<T>{c - h, c + h}; }
  // Standing on feet p and q. By default a box inside their convex hull: where their ranges along
  // one axis overlap, that overlap times the span of both along the other (every such point lies
  // on a segment from one foot to the other); with no overlap either way, the larger foot's box.
  Interval<T> standing(const FootBox<T>& p, const FootBox<T>& q, Axis a) const {
    if (bounding_) return hull(p, q, a);
    // The two candidates, named by their overlap axis; the same choice whichever axis is asked.
    const Interval<T> ox = overlap(p, q, Axis::X), oy = overlap(p, q, Axis::Y);
    const Interval<T> sx = hull(p, q, Axis::X), sy = hull(p, q, Axis::Y);
    const bool fit_x = ox.lo <= ox.hi, fit_y = oy.lo <= oy.hi;
    const T area_x = fit_x ? (ox.hi - ox.lo) * (sy.hi - sy.lo) : T(-1);
    const T area_y = fit_y ? (oy.hi - oy.lo) * (sx.hi - sx.lo) : T(-1);
    if (fit_x && area_x >= area_y) return a == Axis::X ? ox : sy;
    if (fit_y) return a == Axis::X ? sx : oy;
    const FootBox<T>& big = p.hx * p.hy >= q.hx * q.hy ? p : q;
    return box(big.centre(a), big.half(a));
  }
  static Interval<T> overlap(const FootBox<T>& p, const FootBox<T>& q, Axis a) {
    const T plo = p.centre(a) - p.half(a), qlo = q.centre(a) - q.half(a);
    const T phi = p.centre(a) + p.half(a), qhi = q.centre(a) + q.half(a);
    return Interval<T>{plo > qlo ? plo : qlo, phi < qhi ? phi : qhi};
  }
  static Interval<T> hull(const FootBox<T>& p, const FootBox<T>& q, Axis a) {
    const T plo = p.centre(a) - p.half(a), qlo = q.centre(a) - q.half(a);
    const T phi = p.centre(a) + p.half(a), qhi = q.centre(a) + q.half(a);
    return Interval<T>{plo < qlo ? plo : qlo, phi > qhi ? phi : qhi};
  }
  // A phase that starts at offset o (from t_0) has begun at `since` (section 5's tolerance).
  static bool has_begun(T since, T o) {
    return since >= o - phase_tolerance<T>() * (T(1) + std::fabs(o));
  }
  T end_offset(int slot) const { return offset_[slot] + (steps_[slot].t_ss + steps_[slot].t_ds); }
  bool started(T now, int slot) const {
    int hint = slot;
    const QueueLocation<T> l = locate(now, hint);
    if (l.phase == QueuePhase::Standing) return false;
    if (l.phase == QueuePhase::Ended) return true;
    return l.slot >= slot;
  }
  bool ended(T now, int slot) const { return has_begun(now - t0_, end_offset(slot)); }

  template <typename Plan>
  PlanStatus check_form(const Plan& p, T now) const {
    if (!p.complete || p.count < 0 || p.count > Plan::kCapacity || !is_finite(now))
      return PlanStatus::Inconsistent;
    if (p.count > 0 && !is_finite(p.start_time)) return PlanStatus::Inconsistent;
    // r within [first queued index, one past the last]: no gap, nothing before the queue.
    const std::int64_t keep = static_cast<std::int64_t>(p.first_index) - head_;
    if (keep < 0 || keep > count_) return PlanStatus::Inconsistent;
    for (int i = 0; i < p.count; ++i) {
      const Footstep<T> s = p.step(i);
      if (!valid(s)) return PlanStatus::Inconsistent;
      if (static_cast<std::int64_t>(s.index) != static_cast<std::int64_t>(p.first_index) + i)
        return PlanStatus::Inconsistent;
    }
    return PlanStatus::Accepted;
  }

  FootBox<T> feet_[2]{};  // [left, right] before slot 0, S
  Footstep<T> steps_[Capacity]{};
  T offset_[Capacity]{};  // single stance of slot j begins at t0_ + offset_[j], s
  T t0_ = T(0);
  T shift_begin_ = T(0);
  std::int32_t head_ = 0;
  int count_ = 0;
  bool shift_ = false;
  bool bounding_ = false;
};

}  // namespace cmpc
