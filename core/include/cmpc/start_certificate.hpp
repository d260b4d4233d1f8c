// The start certificate of C1 (contract section 11): before the robot moves, what disturbance bounds
// the tick-0 QP can carry from a given start state, which of section 8's three conditions binds,
// and, for given bounds, the shortest initial double stance (on the tick grid) that makes tick 0
// feasible, or why none does. Pure functions of the parameters: fixed memory (one weight vector of
// N on the stack), no heap, bounded loops, Status codes.
//
// The tick-0 QP is evaluated exactly as ContingencyMpc::assemble builds it and check_feasibility
// decides it (the same weights, boxes, DCM, b and interval test, cmpc::contingency_margin), so
// "certified" means: core's own tick-0 check says feasible, bit for bit.
#pragma once
#include <Eigen/Core>
#include <cstdint>

#include "cmpc/disturbance_envelope.hpp"
#include "cmpc/feasibility.hpp"
#include "cmpc/lip_model.hpp"
#include "cmpc/mpc_formulation.hpp"
#include "cmpc/stability_constraint.hpp"
#include "cmpc/zmp_region_plan.hpp"

namespace cmpc {

// Where the robot stands when it is asked to walk, in the frame of the walk's plan (section 5: the
// feet side by side around the origin). A restart (plan ended, safe stop) is a start whose state is
// expressed in the frame of the feet it stands on (restart_state below).
template <typename T>
struct StartState {
  T com = T(0);          // m
  T com_vel = T(0);      // m/s
  T surface_acc = T(0);  // a_0, m/s^2 (measured at the start)
};

// The restart of a robot standing with its feet side by side, their midpoint at `feet_mid` (m) in
// the frame the measurements are in: the new walk's plan is section 5's, re-anchored at the feet.
template <typename T>
StartState<T> restart_state(T com, T com_vel, T surface_acc, T feet_mid) {
  return StartState<T>{com - feet_mid, com_vel, surface_acc};
}

// Section 8's three tick-0 conditions of C1 (section 11.1).
enum class StartCondition : std::uint8_t {
  None = 0,   // nothing binds (feasible, or every value is carried)
  Upper = 1,  // b_u <= xi - L: the upper branch's plan must fit the boxes' low side
  Lower = 2,  // -b_l <= H - xi: the lower branch's plan, the high side
  Width = 3,  // b_u - b_l <= W: both branches from one shared first ZMP
};

constexpr const char* to_string(StartCondition c) {
  switch (c) {
    case StartCondition::None: return "none";
    case StartCondition::Upper: return "upper";
    case StartCondition::Lower: return "lower";
    case StartCondition::Width: return "width";
  }
  return "unknown";
}

// The box sums of the tick-0 QP for one initial double stance (section 11.1), in m.
template <typename T>
struct Tick0Support {
  T omega = T(0);
  T xi = T(0);                 // DCM of the start state
  T s_lo = T(0), s_hi = T(0);  // sum_{i<n} A_i lo_i, A_i hi_i (the shared first n slices)
  T t_lo = T(0), t_hi = T(0);  // sum_{i>=n} A_i lo_i, A_i hi_i
  // The same as section 11.1 writes them, each one sum in index order (for reports):
  T L = T(0), H = T(0);        // sum_i A_i lo_i, sum_i A_i hi_i
  T W = T(0);                  // sum_{i>=n} A_i (hi_i - lo_i)
  T c_upper() const { return xi - L; }  // allowance of b_u
  T c_lower() const { return H - xi; }  // allowance of -b_l
  T c_width() const { return W; }       // allowance of b_u - b_l
};

// What the tick-0 check says for one set of bounds.
template <typename T>
struct Tick0Verdict {
  bool feasible = false;
  T margin = T(0);  // check_feasibility's margin, m of DCM
  StartCondition binding = StartCondition::None;  // the condition with the least slack
  T b_u = T(0), b_l = T(0);
};

// How far one bound can go.
enum class LimitKind : std::uint8_t {
  Limited = 0,    // `value` is the last value tick 0 carries (on the bisection's resolution)
  Unlimited = 1,  // every value is carried: b saturates (the jerk bound) inside the allowance
  None = 2,       // not even the undisturbed value (a_0) is carried: `binding` says why
};

constexpr const char* to_string(LimitKind k) {
  return k == LimitKind::Limited ? "limited" : (k == LimitKind::Unlimited ? "unlimited" : "none");
}

template <typename T>
struct BoundLimit {
  LimitKind kind = LimitKind::None;
  T value = T(0);  // m/s^2, Limited only
  StartCondition binding = StartCondition::None;
  // Section 11.2's logarithm (hold tail, where it applies); has_closed_form false elsewhere.
  bool has_closed_form = false;
  T closed_form = T(0);
};

// The shortest wait before the first step (section 11.3).
enum class WaitKind : std::uint8_t {
  Ready = 0,       // tick 0 is feasible with the configured initial stance
  Wait = 1,        // feasible after `ticks` ticks of extra double stance
  Impossible = 2,  // infeasible even with the whole horizon in double stance
};

constexpr const char* to_string(WaitKind k) {
  return k == WaitKind::Ready ? "ready" : (k == WaitKind::Wait ? "wait" : "impossible");
}

enum class ImpossibleReason : std::uint8_t {
  None = 0,
  StartState = 1,  // even undisturbed bounds (a_min = a_max = a_0) fail: the DCM is out of reach
  Bounds = 2,      // the bounds exceed what the full double stance carries (`binding` says which
                   // condition); only smaller bounds, or a jerk bound whose saturated b fits, start
};

constexpr const char* to_string(ImpossibleReason r) {
  return r == ImpossibleReason::None ? "none" : (r == ImpossibleReason::StartState ? "start state" : "bounds");
}

template <typename T>
struct StartWait {
  WaitKind kind = WaitKind::Impossible;
  std::int32_t ticks = 0;  // extra ticks of initial double stance (Wait), 0 otherwise
  T seconds = T(0);        // ticks * dt
  T T_init = T(0);         // the initial double stance that certifies (Ready, Wait), s
  ImpossibleReason reason = ImpossibleReason::None;
  StartCondition binding = StartCondition::None;  // Impossible: what fails at the full stance
};

// The whole certificate of one axis.
template <typename T>
struct AxisStartCertificate {
  Tick0Support<T> support{};   // at the configured initial stance
  Tick0Verdict<T> verdict{};   // for the configured bounds
  BoundLimit<T> a_max{};       // largest a_max with the configured a_min
  BoundLimit<T> a_min{};       // smallest a_min with the configured a_max
  BoundLimit<T> amplitude{};   // largest A with bounds [-A, A]
  StartWait<T> wait{};         // for the configured bounds
};

namespace detail {

// Fixed iteration count of the bisections: halves a bracket of a few m/s^2 far below the
// resolution of either float or double; the loop also stops when the midpoint stops moving.
inline constexpr int kStartBisectionSteps = 200;

// The DCM, weights and box sums of tick 0 for the plan of `gait` (section 11.1), computed the way
// ContingencyMpc::configure/assemble compute them.
template <typename T, int N>
[[nodiscard]] Status tick0_support(const AxisControllerParams<T>& p, const GaitParams<T>& gait, Axis axis,
                                   int coupled, const StartState<T>& s, Tick0Support<T>& out) {
  if (coupled < 1 || coupled > N) return Status::InvalidHorizon;
  LipModel<T> model;
  Status st = model.configure(p.model);
  if (st != Status::Ok) return st;
  if (!is_finite(p.horizon_time) || !(p.horizon_time > T(0))) return Status::InvalidHorizon;
  const T dt = p.horizon_time / T(N);
  if (!is_finite(dt) || !(dt > T(0))) return Status::InvalidHorizon;
  st = validate(p.bounds);
  if (st != Status::Ok) return st;
  if (!is_finite(s.com) || !is_finite(s.com_vel) || !is_finite(s.surface_acc)) return Status::NonFiniteInput;
  ZmpRegionPlan<T> plan;
  st = plan.configure(gait);
  if (st != Status::Ok) return st;
  Eigen::Matrix<T, N, 1> A;
  stability_weights<T, N>(model.omega(), dt, N, p.tail, A);
  Tick0Support<T> r;
  r.omega = model.omega();
  r.xi = model.dcm(s.com, s.com_vel);
  for (int i = 0; i < N; ++i) {
    const Interval<T> box = plan.region(T(i) * dt, axis);  // tick 0: slice i at (0 + i) dt
    r.L += A(i) * box.lo;
    r.H += A(i) * box.hi;
    if (i < coupled) {
      r.s_lo += A(i) * box.lo;
      r.s_hi += A(i) * box.hi;
    } else {
      r.t_lo += A(i) * box.lo;
      r.t_hi += A(i) * box.hi;
      r.W += A(i) * (box.hi - box.lo);
    }
  }
  out = r;
  return Status::Ok;
}

template <typename T>
Tick0Verdict<T> tick0_verdict(const Tick0Support<T>& sp, const AxisControllerParams<T>& p, const DisturbanceBounds<T>& b,
                              T a0) {
  const EnvelopeSample<T> e = make_envelope(b, a0);
  Tick0Verdict<T> v;
  v.b_u = envelope_integral(e.upper, sp.omega, p.horizon_time, p.tail);
  v.b_l = envelope_integral(e.lower, sp.omega, p.horizon_time, p.tail);
  v.margin = contingency_margin(sp.s_lo, sp.s_hi, sp.t_lo, sp.t_hi, sp.xi - v.b_u, sp.xi - v.b_l);
  v.feasible = v.margin >= T(0);
  const T slack[3] = {sp.c_upper() - v.b_u, sp.c_lower() + v.b_l, sp.c_width() - (v.b_u - v.b_l)};
  int k = 0;
  for (int i = 1; i < 3; ++i)
    if (slack[i] < slack[k]) k = i;
  v.binding = static_cast<StartCondition>(k + 1);
  return v;
}

// Which bound a limit search moves.
enum class Moved : std::uint8_t { AMax, AMin, Amplitude };

template <typename T>
DisturbanceBounds<T> moved_bounds(DisturbanceBounds<T> b, Moved m, T v) {
  if (m == Moved::AMax) b.a_max = v;
  if (m == Moved::AMin) b.a_min = v;
  if (m == Moved::Amplitude) {
    b.a_min = -v;
    b.a_max = v;
  }
  return b;
}

// Section 11.2's logarithm: the ramp time over which (j/w^3)(1 - e^{-w t}) reaches c, as the
// acceleration j t it ramps by; `unlimited` when c is at least the saturation (j/w^3)(1 - e^{-w T_c}).
template <typename T>
T hold_ramp_limit(T j, T omega, T c, T T_c, bool& unlimited) {
  const T r = omega * omega * omega * c / j;
  unlimited = r >= -std::expm1(-omega * T_c);
  if (unlimited || r <= T(0)) return T(0);
  return -(j / omega) * std::log1p(-r);
}

// Closed form of a limit, hold tail (section 11.2): one ramp against each allowance it enters.
template <typename T>
void closed_form_limit(const Tick0Support<T>& sp, const AxisControllerParams<T>& p, Moved m, T a0, BoundLimit<T>& out) {
  const DisturbanceBounds<T>& b = p.bounds;
  const T w2 = sp.omega * sp.omega;
  const T T_c = p.horizon_time;
  bool u1 = false, u2 = false;
  T v = T(0);
  if (m == Moved::AMax) {
    const EnvelopeSample<T> e = make_envelope(b, a0);
    const T b_l = envelope_integral(e.lower, sp.omega, T_c, p.tail);
    const T r1 = hold_ramp_limit(b.j_max, sp.omega, sp.c_upper() - a0 / w2, T_c, u1);
    const T r2 = hold_ramp_limit(b.j_max, sp.omega, sp.c_width() + b_l - a0 / w2, T_c, u2);
    v = a0 + (u1 ? r2 : (u2 ? r1 : (r1 < r2 ? r1 : r2)));
  } else if (m == Moved::AMin) {
    const EnvelopeSample<T> e = make_envelope(b, a0);
    const T b_u = envelope_integral(e.upper, sp.omega, T_c, p.tail);
    const T r1 = hold_ramp_limit(-b.j_min, sp.omega, sp.c_lower() + a0 / w2, T_c, u1);
    const T r2 = hold_ramp_limit(-b.j_min, sp.omega, sp.c_width() - b_u + a0 / w2, T_c, u2);
    v = a0 - (u1 ? r2 : (u2 ? r1 : (r1 < r2 ? r1 : r2)));
  } else {
    // Symmetric bounds: one logarithm per condition only when both ramps start at 0 alike.
    if (!(a0 == T(0)) || !(b.j_min == -b.j_max)) return;
    bool u3 = false;
    const T r1 = hold_ramp_limit(b.j_max, sp.omega, sp.c_upper(), T_c, u1);
    const T r2 = hold_ramp_limit(b.j_max, sp.omega, sp.c_lower(), T_c, u2);
    const T r3 = hold_ramp_limit(b.j_max, sp.omega, sp.c_width() / T(2), T_c, u3);
    bool any = false;
    const T rs[3] = {r1, r2, r3};
    const bool us[3] = {u1, u2, u3};
    for (int i = 0; i < 3; ++i)
      if (!us[i] && (!any || rs[i] < v)) {
        v = rs[i];
        any = true;
      }
    if (!any) return;
  }
  if (u1 && u2) return;
  out.has_closed_form = true;
  out.closed_form = v;
}

// The last value of bound `m` that tick 0 carries, by bisection on envelope_integral between the
// undisturbed value (a_0, or |a_0| for the amplitude) and the saturation (section 11.2).
template <typename T>
BoundLimit<T> bound_limit(const Tick0Support<T>& sp, const AxisControllerParams<T>& p, Moved m, T a0) {
  const DisturbanceBounds<T>& b = p.bounds;
  const T T_c = p.horizon_time;
  // `dir` is the direction the bound moves to carry more; v0 the undisturbed value, v_sat the value
  // past which b no longer changes (the ramp does not reach its cap within the horizon).
  T v0 = a0, v_sat = a0 + b.j_max * T_c, dir = T(1);
  if (m == Moved::AMin) {
    v_sat = a0 + b.j_min * T_c;
    dir = T(-1);
  } else if (m == Moved::Amplitude) {
    v0 = a0 < T(0) ? -a0 : a0;
    const T j = b.j_max > -b.j_min ? b.j_max : -b.j_min;
    v_sat = v0 + j * T_c;
  }
  const auto ok = [&](T v) { return tick0_verdict(sp, p, moved_bounds(b, m, v), a0).feasible; };
  BoundLimit<T> r;
  if (!ok(v0)) {
    r.kind = LimitKind::None;
    r.binding = tick0_verdict(sp, p, moved_bounds(b, m, v0), a0).binding;
    return r;
  }
  if (ok(v_sat)) {
    r.kind = LimitKind::Unlimited;
  } else {
    T lo = v0, hi = v_sat;  // ok(lo), !ok(hi)
    for (int it = 0; it < kStartBisectionSteps; ++it) {
      const T mid = lo + (hi - lo) / T(2);
      if (!(dir * (mid - lo) > T(0)) || !(dir * (hi - mid) > T(0))) break;
      (ok(mid) ? lo : hi) = mid;
    }
    r.kind = LimitKind::Limited;
    r.value = lo;
    r.binding = tick0_verdict(sp, p, moved_bounds(b, m, hi), a0).binding;
  }
  if (p.tail == TailMode::Hold) closed_form_limit(sp, p, m, a0, r);
  return r;
}

}  // namespace detail

// The shortest initial double stance T_init + m dt (m = 0, 1, ...) whose tick 0 carries the
// bounds of `p` from `s`, with `gait.T_init` the configured one (section 11.3). The scan ends once
// every slice of the horizon lies in the initial stance (m dt >= T_c - T_init): nothing changes after.
template <typename T, int N>
[[nodiscard]] Status shortest_initial_stance(const AxisControllerParams<T>& p, const GaitParams<T>& gait, Axis axis,
                                             int coupled, const StartState<T>& s, StartWait<T>& out) {
  const T dt = p.horizon_time / T(N);
  GaitParams<T> g = gait;
  Tick0Support<T> sp;
  Tick0Verdict<T> v;
  for (std::int32_t m = 0; m <= N + 1; ++m) {
    g.T_init = gait.T_init + T(m) * dt;
    const Status st = detail::tick0_support<T, N>(p, g, axis, coupled, s, sp);
    if (st != Status::Ok) return st;
    v = detail::tick0_verdict(sp, p, p.bounds, s.surface_acc);
    if (v.feasible) {
      StartWait<T> w;
      w.kind = m == 0 ? WaitKind::Ready : WaitKind::Wait;
      w.ticks = m;
      w.seconds = T(m) * dt;
      w.T_init = g.T_init;
      out = w;
      return Status::Ok;
    }
    if (g.T_init >= p.horizon_time) break;  // the whole horizon in the initial stance
  }
  StartWait<T> w;
  w.kind = WaitKind::Impossible;
  w.binding = v.binding;
  DisturbanceBounds<T> still = p.bounds;  // the undisturbed bounds: a_min = a_max = a_0
  still.a_min = s.surface_acc;
  still.a_max = s.surface_acc;
  w.reason = detail::tick0_verdict(sp, p, still, s.surface_acc).feasible ? ImpossibleReason::Bounds
                                                                         : ImpossibleReason::StartState;
  out = w;
  return Status::Ok;
}

// The certificate of C1 (ContingencyMpc<T, N, coupled>) on one axis: the configured bounds'
// verdict, the three limits and the wait, all for `gait.T_init` and start state `s`.
template <typename T, int N>
[[nodiscard]] Status certify_axis_start(const AxisControllerParams<T>& p, const GaitParams<T>& gait, Axis axis,
                                        int coupled, const StartState<T>& s, AxisStartCertificate<T>& out) {
  AxisStartCertificate<T> c;
  Status st = detail::tick0_support<T, N>(p, gait, axis, coupled, s, c.support);
  if (st != Status::Ok) return st;
  const T a0 = s.surface_acc;
  c.verdict = detail::tick0_verdict(c.support, p, p.bounds, a0);
  c.a_max = detail::bound_limit(c.support, p, detail::Moved::AMax, a0);
  c.a_min = detail::bound_limit(c.support, p, detail::Moved::AMin, a0);
  c.amplitude = detail::bound_limit(c.support, p, detail::Moved::Amplitude, a0);
  st = shortest_initial_stance<T, N>(p, gait, axis, coupled, s, c.wait);
  if (st != Status::Ok) return st;
  out = c;
  return Status::Ok;
}

// The largest symmetric amplitude A (bounds [-A, A], the jerk bounds of `p`) that tick 0 carries
// from `s` with initial stance `gait.T_init`: the amplitude part of the certificate alone.
template <typename T, int N>
[[nodiscard]] Status certify_amplitude(const AxisControllerParams<T>& p, const GaitParams<T>& gait, Axis axis,
                                       int coupled, const StartState<T>& s, Tick0Support<T>& support,
                                       BoundLimit<T>& out) {
  const Status st = detail::tick0_support<T, N>(p, gait, axis, coupled, s, support);
  if (st != Status::Ok) return st;
  out = detail::bound_limit(support, p, detail::Moved::Amplitude, s.surface_acc);
  return Status::Ok;
}

}  // namespace cmpc
