// Predetermined straight-walking footstep plan and the ZMP admissible region over time (contract
// section 5, paper section III-B.3 and IV). Pure functions of the gait parameters: no state, no
// allocation; any time t >= 0 can be asked. Since section 12 this is the straight-walk planner:
// the controllers take their regions from the footstep queue it fills (straight_walk_planner.hpp);
// region() here stays the reference the queue is checked against.
#pragma once
#include <cmath>
#include <cstdint>

#include "cmpc/numeric.hpp"
#include "cmpc/status.hpp"

namespace cmpc {

enum class Axis : unsigned char { X = 0, Y = 1 };
enum class InitRegion : unsigned char {
  Hull,    // default: bounding box of both feet during the initial double stance
  Moving,  // a foot-sized box moving from the feet's midpoint to the first stance foot
};
enum class PlanEnd : unsigned char {
  Continue,  // default: the plan goes on with the same stride past the simulated steps
  Stop,      // after the last step: the bounding box of the two final feet, for ever
};
enum class Foot : unsigned char { Right, Left };

template <typename T>
struct GaitParams {
  T s_x = T(0.05);    // stride, m
  T s_y = T(0.10);    // step width (distance between the feet's centres), m
  T d_x = T(0.02);    // foot size, m
  T d_y = T(0.02);
  int steps = 7;      // simulated steps
  T T_ss = T(0.10);   // single stance, s
  T T_ds = T(0.05);   // double stance after each step, s (0 allowed: the region jumps)
  T T_init = T(0.25); // initial double stance, s
  InitRegion init_region = InitRegion::Hull;
  PlanEnd plan_end = PlanEnd::Continue;
  Foot first = Foot::Right;  // the foot that swings in step 1
};

enum class StancePhase : unsigned char { InitialDouble, Single, Double, Final };

// Where the plan is at time t.
template <typename T>
struct GaitPhase {
  StancePhase phase = StancePhase::InitialDouble;
  int step = 0;          // 0 during the initial double stance, s >= 1 during step s
  T fraction = T(0);     // progress through a double stance or the initial one (0..1)
};

template <typename T>
struct Interval {
  T lo = T(0);
  T hi = T(0);
  T centre() const { return (lo + hi) / T(2); }
};

template <typename T>
class ZmpRegionPlan {
 public:
  [[nodiscard]] Status configure(const GaitParams<T>& g) {
    const bool finite = is_finite(g.s_x) && is_finite(g.s_y) && is_finite(g.d_x) &&
                        is_finite(g.d_y) && is_finite(g.T_ss) && is_finite(g.T_ds) &&
                        is_finite(g.T_init);
    if (!finite || g.d_x <= T(0) || g.d_y <= T(0) || g.T_ss <= T(0) || g.T_ds < T(0) ||
        g.T_init < T(0) || g.s_y < T(0) || g.steps < 1)
      return Status::InvalidGait;
    gait_ = g;
    configured_ = true;
    return Status::Ok;
  }
  bool configured() const { return configured_; }
  const GaitParams<T>& gait() const { return gait_; }

  T step_period() const { return gait_.T_ss + gait_.T_ds; }
  // Duration of a run of `steps` steps: T_init + steps (T_ss + T_ds).
  T walk_duration() const { return gait_.T_init + T(gait_.steps) * step_period(); }

  GaitPhase<T> phase(T t) const {
    GaitPhase<T> p;
    const T tol = phase_tolerance<T>();
    if (t < gait_.T_init * (T(1) - tol) - tol) {
      const T f = gait_.T_init > T(0) ? t / gait_.T_init : T(1);
      p.fraction = f < T(0) ? T(0) : (f > T(1) ? T(1) : f);
      return p;
    }
    const T since = t - gait_.T_init;
    const T period = step_period();
    int s = static_cast<int>(std::floor(since / period + tol));
    if (s < 0) s = 0;
    if (gait_.plan_end == PlanEnd::Stop && s >= gait_.steps) {
      p.phase = StancePhase::Final;
      p.step = gait_.steps;
      return p;
    }
    p.step = s + 1;
    const T in_step = since - T(s) * period;
    if (gait_.T_ds <= T(0) || in_step < gait_.T_ss - tol * (T(1) + gait_.T_ss)) {
      p.phase = StancePhase::Single;
      return p;
    }
    p.phase = StancePhase::Double;
    T f = (in_step - gait_.T_ss) / gait_.T_ds;
    p.fraction = f < T(0) ? T(0) : (f > T(1) ? T(1) : f);
    return p;
  }

  // Centre of the foot that lands at the end of step s (s = 0: the stance foot of step 1).
  T landing(int s, Axis axis) const {
    if (axis == Axis::X) return T(s) * gait_.s_x;
    // Step s swings `first` for odd s; the foot that lands at s = 0 is the other one.
    const bool odd = (s % 2) != 0;
    const Foot foot = odd ? gait_.first : other(gait_.first);
    return foot == Foot::Right ? -gait_.s_y / T(2) : gait_.s_y / T(2);
  }

  Interval<T> region(T t, Axis axis) const { return region_at(phase(t), axis); }

  Interval<T> region_at(const GaitPhase<T>& p, Axis axis) const {
    const T half = (axis == Axis::X ? gait_.d_x : gait_.d_y) / T(2);
    switch (p.phase) {
      case StancePhase::InitialDouble: {
        if (gait_.init_region == InitRegion::Hull) {
          const T a = landing(0, axis), b = first_swing_start(axis);
          return hull(a, b, half);
        }
        // Moving: from the midpoint of the feet to the first stance foot over T_init.
        const T stance = landing(0, axis);
        const T mid = (stance + first_swing_start(axis)) / T(2);
        return box(mid + (stance - mid) * p.fraction, half);
      }
      case StancePhase::Single: return box(landing(p.step - 1, axis), half);
      case StancePhase::Double: {
        const T f = landing(p.step - 1, axis), g = landing(p.step, axis);
        return box(f + (g - f) * p.fraction, half);
      }
      case StancePhase::Final: return hull(landing(gait_.steps, axis), landing(gait_.steps - 1, axis), half);
    }
    return box(T(0), half);
  }

  // Where the first swing foot stands before it swings: beside the stance foot at x = 0.
  T first_swing_start(Axis axis) const {
    if (axis == Axis::X) return T(0);
    return gait_.first == Foot::Right ? -gait_.s_y / T(2) : gait_.s_y / T(2);
  }
  // The foot that swings in step s >= 1 (`first` for odd s); s = 0: the first stance foot.
  Foot swing_foot(int s) const { return (s % 2) != 0 ? gait_.first : other(gait_.first); }
  static Foot other(Foot f) { return f == Foot::Right ? Foot::Left : Foot::Right; }

 private:
  static Interval<T> box(T c, T half) { return Interval<T>{c - half, c + half}; }
  static Interval<T> hull(T a, T b, T half) {
    return a < b ? Interval<T>{a - half, b + half} : Interval<T>{b - half, a + half};
  }

  GaitParams<T> gait_{};
  bool configured_ = false;
};

}  // namespace cmpc
