// What a safe stop commands (SafeStopPolicy::FreezeGait): the gait clock frozen at entry, the ZMP
// brought to the centre of the support the feet give at that instant, through a slew limit, and
// kept there -- balancing the robot's divergent component of motion (DCM) over that point while
// fresh robot states come, the centre itself while they do not.
//
// Support at the frozen time t (core's ZmpRegionPlan, contract section 5; a planner's queue below):
//   initial or final double stance, or a double stance between steps -> the hull of both feet
//     (its centre is the feet's midpoint: the widest support, "double support where the feet allow")
//   single stance -> the stance foot's box
// Balance law, per axis, on the LIP in the surface frame (xdd = w^2 (x - p) - a):
//   xi = x + xd / w (the DCM), xi_dot = w (xi - p) - a / w; choosing
//   p = xi + (k / w) (xi - c) - a / w^2 gives xi_dot = -k (xi - c): the DCM converges to the
//   centre c at rate k (1/s), and the COM follows it. p is clamped to the support.
// Pure functions, no state, no allocation.
#pragma once
#include "cmpc/footstep_queue.hpp"
#include "cmpc/zmp_region_plan.hpp"

namespace cmpc::fw {

// The support the feet give at time t of the plan.
template <typename T>
Interval<double> stop_support(const ZmpRegionPlan<T>& plan, double t, Axis axis) {
  const GaitParams<T>& g = plan.gait();
  const GaitPhase<T> p = plan.phase(static_cast<T>(t));
  const double half = static_cast<double>(axis == Axis::X ? g.d_x : g.d_y) / 2.0;
  auto hull = [half](double a, double b) {
    return a < b ? Interval<double>{a - half, b + half} : Interval<double>{b - half, a + half};
  };
  switch (p.phase) {
    case StancePhase::InitialDouble: {
      // The swing foot of step 1 stands beside the stance foot, at x = 0.
      const double swing_start = axis == Axis::X ? 0.0 : static_cast<double>(plan.landing(-1, Axis::Y));
      return hull(static_cast<double>(plan.landing(0, axis)), swing_start);
    }
    case StancePhase::Double:
      return hull(static_cast<double>(plan.landing(p.step - 1, axis)), static_cast<double>(plan.landing(p.step, axis)));
    case StancePhase::Single:
    case StancePhase::Final: {
      const Interval<T> r = plan.region_at(p, axis);
      return Interval<double>{static_cast<double>(r.lo), static_cast<double>(r.hi)};
    }
  }
  return Interval<double>{-half, half};
}

// The same from a planner's footstep queue (contract section 12) at its time t: in single stance
// the stance foot's box; otherwise the box inside the two feet in contact (never section 5's
// bounding box, whose corners can leave the feet).
template <typename T, int Capacity>
Interval<double> stop_support(const FootstepQueue<T, Capacity>& q, double t, Axis axis) {
  int hint = 0;
  const QueueLocation<T> l = q.locate(static_cast<T>(t), hint);
  Interval<T> r{};
  switch (l.phase) {
    case QueuePhase::Single:
    case QueuePhase::Ended: r = q.region_at(l, axis); break;
    case QueuePhase::Double: r = q.two_feet_box(q.stance_box(l.slot), q.step(l.slot).box, axis); break;
    case QueuePhase::Standing: r = q.two_feet_box(q.foot(Foot::Left), q.foot(Foot::Right), axis); break;
  }
  return Interval<double>{static_cast<double>(r.lo), static_cast<double>(r.hi)};
}

// The balance law above; `gain` is k in 1/s. Clamped to the support.
inline double balance_zmp(double com, double com_vel, double surface_acc, double omega, double gain,
                          const Interval<double>& support) {
  const double xi = com + com_vel / omega;
  const double c = support.centre();
  double p = xi + gain / omega * (xi - c) - surface_acc / (omega * omega);
  if (!(p >= support.lo)) p = support.lo;  // NaN too: the edge, never a non-finite command
  if (p > support.hi) p = support.hi;
  return p;
}

// One rate-limited step from `from` towards `to`, at most `max_step` (m).
inline double slew(double from, double to, double max_step) {
  if (to > from + max_step) return from + max_step;
  if (to < from - max_step) return from - max_step;
  return to;
}

}  // namespace cmpc::fw
