// Assembly of one axis's tick QP for C1 (CMPC, paper eq. 15) and C2 (the paper's modified
// intrinsically stable MPC), contract sections 4-6. Sizes are template parameters; all storage is
// in the objects; nothing allocates; failure is a Status.
#pragma once
#include <cstdint>

#include "cmpc/condensed_qp.hpp"
#include "cmpc/disturbance_envelope.hpp"
#include "cmpc/feasibility.hpp"
#include "cmpc/lip_model.hpp"
#include "cmpc/footstep_queue.hpp"
#include "cmpc/stability_constraint.hpp"
#include "cmpc/straight_walk_planner.hpp"
#include "cmpc/zmp_region_plan.hpp"

namespace cmpc {

// Everything one axis's controller needs besides the gait.
template <typename T>
struct AxisControllerParams {
  LipParams<T> model{};
  T horizon_time = T(1);  // T_c, s
  TailMode tail = TailMode::Hold;
  T w_prev = T(0);        // weight of (U[0] - z_prev)^2, m^-2 (paper: 0)
  DisturbanceBounds<T> bounds{};
  T rho_scale = T(1e6);   // fallback slack weight, times the Hessian's largest diagonal entry
};

// What a tick measured, in the surface frame S, at t_k.
template <typename T>
struct AxisMeasurement {
  T com = T(0);          // m
  T com_vel = T(0);      // m/s
  T surface_acc = T(0);  // m/s^2
  // No fresh measurement of a_k (sensors stale or excluded): C1's envelope starts at the full
  // bounds (upper branch at a_max, lower at a_min) so the contingency covers the unknown value;
  // surface_acc then carries the last good value, which C2 (no envelope) and telemetry use.
  bool surface_acc_unknown = false;
};

// Per-tick telemetry of the assembly.
template <typename T>
struct TickTerms {
  T dcm = T(0);
  T b[2] = {T(0), T(0)};  // b_u, b_l (C1); b (C2) in b[0]
  bool bound_violation = false;  // a_k outside [a_min, a_max], reported, not clamped
  FeasibilityReport<T> feasibility{};
};

namespace detail {

template <typename T, int N>
class MpcAxisBase {
  static_assert(N >= 1, "horizon N must be at least 1");

 public:
  [[nodiscard]] Status configure(const AxisControllerParams<T>& p, const GaitParams<T>& gait,
                                 Axis axis) {
    configured_ = false;
    Status s = model_.configure(p.model);
    if (s != Status::Ok) return s;
    if (!is_finite(p.horizon_time) || !(p.horizon_time > T(0))) return Status::InvalidHorizon;
    const T dt = p.horizon_time / T(N);
    if (!is_finite(dt) || !(dt > T(0))) return Status::InvalidHorizon;
    s = validate(p.bounds);
    if (s != Status::Ok) return s;
    if (!is_finite(p.w_prev) || p.w_prev < T(0) || !is_finite(p.rho_scale) || !(p.rho_scale > T(0)))
      return Status::InvalidWeight;
    s = plan_.configure(gait);
    if (s != Status::Ok) return s;
    params_ = p;
    axis_ = axis;
    dt_ = dt;
    stability_weights<T, N>(model_.omega(), dt_, N, p.tail, A_);
    configured_ = true;
    return Status::Ok;
  }

  bool configured() const { return configured_; }
  T dt() const { return dt_; }
  T omega() const { return model_.omega(); }
  const LipModel<T>& model() const { return model_; }
  const ZmpRegionPlan<T>& plan() const { return plan_; }
  const AxisControllerParams<T>& params() const { return params_; }
  Axis axis() const { return axis_; }
  const Eigen::Matrix<T, N, 1>& stability_weights_vector() const { return A_; }

  // z_prev at tick 0: the region centre at t = 0.
  T initial_zmp() const { return region_of_plan(T(0)).centre(); }

  // Centre of the support region at t_k = k dt: the command a safe mode holds.
  T region_centre(std::int64_t k) const { return region_of_plan(T(k) * dt_).centre(); }

  // The straight-walk planner's steps for tick k's whole horizon in one queue (contract section
  // 12; assemble() slides a smaller window over the same steps). False when not configured or
  // when the horizon sees more steps than the queue holds.
  [[nodiscard]] bool planned_queue(std::int64_t k, FootstepQueue<T>& q) const {
    if (!configured_ || k < 0) return false;
    return fill_straight_walk(plan_, T(k) * dt_, T(k + N - 1) * dt_, q);
  }

  // Turns an assembled QP into the always-feasible fallback of contract section 8: a slack on each
  // stability row, weighted by rho = rho_scale * max diag(P); boxes stay hard.
  void make_fallback(CondensedQp<T, N>& qp) const {
    qp.soft = true;
    qp.rho = fallback_rho(qp);
  }

 protected:
  // What every assemble() checks before its boxes: configured, finite inputs, k >= 0.
  [[nodiscard]] Status check_tick(std::int64_t k, const AxisMeasurement<T>& m, T z_prev) const {
    if (!configured_) return Status::NotConfigured;
    if (!is_finite(m.com) || !is_finite(m.com_vel) || !is_finite(m.surface_acc) || !is_finite(z_prev))
      return Status::NonFiniteInput;
    return k < 0 ? Status::InvalidHorizon : Status::Ok;
  }

  // The region at t through the planner's queue: one time needs at most 3 steps (the one before
  // the step under way, that step, the next). The plan's own region when the queue cannot be
  // filled, which configure() rules out.
  CMPC_NOINLINE Interval<T> region_of_plan(T t) const {
    FootstepQueue<T, 4> q;
    if (!configured_ || !fill_straight_walk(plan_, t, t, q)) return plan_.region(t, axis_);
    return q.region(t, axis_);
  }

  // Tick k's boxes from the straight-walk planner through a sliding window of the footstep queue
  // (kPlannerWindow steps: the planner tops it up as the slices advance, contract section 12), so
  // any horizon length fits. CMPC_NOINLINE: the window's frame ends here, before any solve. False
  // only when not configured.
  static constexpr int kPlannerWindow = 4;
  CMPC_NOINLINE bool fill_planned_boxes(std::int64_t k, CondensedQp<T, N>& qp) const {
    FootstepQueue<T, kPlannerWindow> q;
    int next = 0;
    if (!configured_ || k < 0 || !fill_straight_walk(plan_, T(k) * dt_, T(k) * dt_, q, &next)) return false;
    int hint = 0;  // slices are in time order: one sweep over the queue
    for (int i = 0; i < N; ++i) {
      const T t = T(k + i) * dt_;
      if (!top_up_straight_walk(plan_, t, q, next, hint)) return false;
      const Interval<T> r = q.region(t, axis_, hint);
      qp.lb(i) = r.lo;
      qp.ub(i) = r.hi;
    }
    return true;
  }

  // Boxes from a queue: slice i at (k + i) dt.
  template <int Capacity>
  void fill_boxes(std::int64_t k, const FootstepQueue<T, Capacity>& queue, CondensedQp<T, N>& qp) const {
    int hint = 0;  // slices are in time order: one sweep over the queue
    for (int i = 0; i < N; ++i) {
      const Interval<T> r = queue.region(T(k + i) * dt_, axis_, hint);
      qp.lb(i) = r.lo;
      qp.ub(i) = r.hi;
    }
  }

  // Common part of C1 and C2 besides the boxes: weights and cost.
  void fill_common(T z_prev, CondensedQp<T, N>& qp) const {
    qp.horizon = N;
    qp.diff_weight = T(2);
    qp.h0 = T(2) * params_.w_prev;
    qp.q0 = T(-2) * params_.w_prev * z_prev;
    qp.A = A_;
    qp.soft = false;
    qp.rho = T(0);
  }

  // Interior diagonal of diff_weight * C'C is 2 diff_weight; h0 adds at index 0.
  T fallback_rho(const CondensedQp<T, N>& qp) const {
    T max_diag = N >= 3 ? T(2) * qp.diff_weight : (N == 2 ? qp.diff_weight : T(0));
    const T d0 = (N >= 2 ? qp.diff_weight : T(0)) + qp.h0;
    if (d0 > max_diag) max_diag = d0;
    if (!(max_diag > T(0))) max_diag = T(1);
    return params_.rho_scale * max_diag;
  }

  LipModel<T> model_{};
  ZmpRegionPlan<T> plan_{};
  AxisControllerParams<T> params_{};
  Axis axis_ = Axis::X;
  T dt_ = T(0);
  Eigen::Matrix<T, N, 1> A_ = Eigen::Matrix<T, N, 1>::Zero();
  bool configured_ = false;
};

// The two assemble() front-ends of both formulations around each one's finish() (everything but
// the boxes; CRTP: Derived::finish(m, z_prev, qp, terms)).
template <typename Derived, typename T, int N>
class MpcAssembly : public MpcAxisBase<T, N> {
 public:
  // Fills `qp` for tick k (t_k = k dt), its boxes from the straight-walk planner's queue. On error
  // nothing in `qp` or `terms` is meaningful.
  [[nodiscard]] Status assemble(std::int64_t k, const AxisMeasurement<T>& m, T z_prev,
                                CondensedQp<T, N>& qp, TickTerms<T>& terms) const {
    const Status s = this->check_tick(k, m, z_prev);
    if (s != Status::Ok) return s;
    if (!this->fill_planned_boxes(k, qp)) return Status::InvalidGait;
    return static_cast<const Derived&>(*this).finish(m, z_prev, qp, terms);
  }

  // The same with the boxes from a given footstep queue (a planner's, contract section 12).
  template <int Capacity>
  [[nodiscard]] Status assemble(std::int64_t k, const FootstepQueue<T, Capacity>& queue,
                                const AxisMeasurement<T>& m, T z_prev, CondensedQp<T, N>& qp,
                                TickTerms<T>& terms) const {
    const Status s = this->check_tick(k, m, z_prev);
    if (s != Status::Ok) return s;
    this->fill_boxes(k, queue, qp);
    return static_cast<const Derived&>(*this).finish(m, z_prev, qp, terms);
  }
};

}  // namespace detail

// C1: contingency MPC with two worst-case branches whose first n elements are shared.
template <typename T, int N, int n = 1>
class ContingencyMpc : public detail::MpcAssembly<ContingencyMpc<T, N, n>, T, N> {
  static_assert(n >= 1 && n <= N, "contingency length n must satisfy 1 <= n <= N");

 public:
  static constexpr int kHorizon = N;
  static constexpr int kCoupled = n;
  static constexpr ControllerKind kKind = ControllerKind::Contingency;

 private:
  friend class detail::MpcAssembly<ContingencyMpc, T, N>;
  // Everything but the boxes.
  [[nodiscard]] Status finish(const AxisMeasurement<T>& m, T z_prev, CondensedQp<T, N>& qp,
                              TickTerms<T>& terms) const {
    qp.kind = ControllerKind::Contingency;
    qp.coupled = n;
    this->fill_common(z_prev, qp);
    EnvelopeSample<T> env = make_envelope(this->params_.bounds, m.surface_acc);
    if (m.surface_acc_unknown) {
      env.upper = make_envelope(this->params_.bounds, this->params_.bounds.a_max).upper;
      env.lower = make_envelope(this->params_.bounds, this->params_.bounds.a_min).lower;
      env.above_bound = false;
      env.below_bound = false;
    }
    const T omega = this->omega();
    terms.dcm = this->model_.dcm(m.com, m.com_vel);
    terms.b[0] = envelope_integral(env.upper, omega, this->params_.horizon_time, this->params_.tail);
    terms.b[1] = envelope_integral(env.lower, omega, this->params_.horizon_time, this->params_.tail);
    terms.bound_violation = env.bound_violation();
    qp.rhs[0] = terms.dcm - terms.b[0];
    qp.rhs[1] = terms.dcm - terms.b[1];
    terms.feasibility = check_feasibility(qp);
    return Status::Ok;
  }

};

// C2: the paper's modified intrinsically stable MPC: the surface acceleration is assumed to stay at
// a_k over the horizon (and after it, with the hold tail).
template <typename T, int N>
class RegularMpc : public detail::MpcAssembly<RegularMpc<T, N>, T, N> {

 public:
  static constexpr int kHorizon = N;
  static constexpr ControllerKind kKind = ControllerKind::Regular;

 private:
  friend class detail::MpcAssembly<RegularMpc, T, N>;
  [[nodiscard]] Status finish(const AxisMeasurement<T>& m, T z_prev, CondensedQp<T, N>& qp,
                              TickTerms<T>& terms) const {
    qp.kind = ControllerKind::Regular;
    qp.coupled = 0;
    this->fill_common(z_prev, qp);
    const T omega = this->omega();
    const T w2 = omega * omega;
    const DisturbanceBounds<T>& bd = this->params_.bounds;
    terms.dcm = this->model_.dcm(m.com, m.com_vel);
    terms.b[0] = this->params_.tail == TailMode::Hold
                     ? m.surface_acc / w2
                     : m.surface_acc * -std::expm1(-omega * this->params_.horizon_time) / w2;
    terms.b[1] = terms.b[0];
    terms.bound_violation = m.surface_acc > bd.a_max || m.surface_acc < bd.a_min;
    qp.rhs[0] = terms.dcm - terms.b[0];
    qp.rhs[1] = qp.rhs[0];
    terms.feasibility = check_feasibility(qp);
    return Status::Ok;
  }
};

}  // namespace cmpc
