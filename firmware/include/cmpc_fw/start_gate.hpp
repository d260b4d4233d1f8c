// The loop's start gate (the start policy, loop_settings.hpp): core's start certificate of C1
// (core/include/cmpc/start_certificate.hpp, docs/formulation.md section 11) on both axes, reduced
// to what the loop keeps and reports: the verdict, the wait, the certifiable bounds per axis.
//
// Computed once, at configure(): the certificate's wait search costs about N^2 region evaluations
// and one N-sized weight vector on the stack, which no tick can afford. The start state it
// certifies is the nominal one of the gait plan (COM at rest at the plan's origin, a_0 = 0, as the
// simulator's plant starts); the bounds cannot change at run time, so nothing re-certifies.
// The same rule as the simulator's [start] policy (tools/sim/src/start_policy.cpp): the longest
// wait over the axes, the wait applied by extending the gait's initial stance T_init, for C1 and C2.
#pragma once
#include <cstdint>

#include "cmpc/mpc_formulation.hpp"
#include "cmpc/start_certificate.hpp"
#include "cmpc_fw/loop_settings.hpp"

namespace cmpc::fw {

// What the certificate decided (ControllerDiagnostics page start_verdict).
enum class StartVerdict : std::uint8_t {
  NotChecked = 0,  // policy none: no certificate, the walk starts on the enable
  Ready = 1,       // tick 0 is certified with the configured initial stance
  Wait = 2,        // certified after start_report().wait_s of extra double stance (policy wait)
  Refused = 3,     // certified only after a wait the policy does not take (refuse, or > max_wait)
  Impossible = 4,  // no initial stance certifies the bounds (the certificate's reason on `axis`)
};
constexpr const char* to_string(StartVerdict v) {
  switch (v) {
    case StartVerdict::NotChecked: return "not_checked";
    case StartVerdict::Ready: return "ready";
    case StartVerdict::Wait: return "wait";
    case StartVerdict::Refused: return "refused";
    case StartVerdict::Impossible: return "impossible";
  }
  return "unknown";
}

struct StartReport {
  StartVerdict verdict = StartVerdict::NotChecked;
  std::int32_t wait_ticks = 0;  // the certified extra initial stance, ticks (Wait, Refused)
  double wait_s = 0.0;          // the same in s
  double T_init = 0.0;          // s: the initial stance the walk starts with (Wait: extended)
  std::uint8_t axis = 0;        // the axis that needs the longest wait or cannot start (0 x, 1 y)
  StartCondition binding = StartCondition::None;  // section 8's condition that binds there
  ImpossibleReason reason = ImpossibleReason::None;
  // With the configured initial stance: the largest a_max (with the configured a_min) and the
  // smallest a_min (with the configured a_max) tick 0 carries, per axis, m/s^2 (Limited only).
  LimitKind a_max_kind[2] = {LimitKind::None, LimitKind::None};
  LimitKind a_min_kind[2] = {LimitKind::None, LimitKind::None};
  double a_max[2] = {0.0, 0.0};
  double a_min[2] = {0.0, 0.0};
  // The walk may start (the state machine's event C).
  bool certified(StartPolicy p) const {
    return p == StartPolicy::None || verdict == StartVerdict::Ready || verdict == StartVerdict::Wait;
  }
};

namespace detail {
// C1's contingency length n of a formulation; C2 is certified as C1 with n = 1 (as the simulator).
template <typename F>
struct CoupledOf {
  static constexpr int value = 1;
};
template <typename T, int N, int n>
struct CoupledOf<ContingencyMpc<T, N, n>> {
  static constexpr int value = n;
};

// One axis's certificate into the report: its limits, and its wait if it is the longest so far.
// The pieces certify_axis_start is made of (the same functions, the same results), called one by
// one: its whole-certificate copies (and the amplitude limit, which the loop does not report) would
// add about 1 KB to the loop's deepest stack path, configure() (measured on the Cortex-M7 image).
template <typename Scalar, int N, int n>
[[nodiscard]] Status certify_start_axis(const LoopSettings& s, int a, StartReport& r, bool& impossible) {
  const AxisControllerParams<Scalar> p = cast<Scalar>(s.axis[a]);
  const GaitParams<Scalar> g = cast<Scalar>(s.gait);
  const StartState<Scalar> at_rest{};  // the plan's origin, at rest, a_0 = 0
  const Axis axis = a == 0 ? Axis::X : Axis::Y;
  Tick0Support<Scalar> sp;
  Status st = cmpc::detail::tick0_support<Scalar, N>(p, g, axis, n, at_rest, sp);
  if (st != Status::Ok) return st;
  const BoundLimit<Scalar> a_max = cmpc::detail::bound_limit(sp, p, cmpc::detail::Moved::AMax, at_rest.surface_acc);
  const BoundLimit<Scalar> a_min = cmpc::detail::bound_limit(sp, p, cmpc::detail::Moved::AMin, at_rest.surface_acc);
  r.a_max_kind[a] = a_max.kind;
  r.a_min_kind[a] = a_min.kind;
  r.a_max[a] = static_cast<double>(a_max.value);
  r.a_min[a] = static_cast<double>(a_min.value);
  if (impossible) return Status::Ok;  // the first impossible axis is the one reported
  StartWait<Scalar> w;
  st = shortest_initial_stance<Scalar, N>(p, g, axis, n, at_rest, w);
  if (st != Status::Ok) return st;
  if (w.kind == WaitKind::Impossible) {
    impossible = true;
    r.axis = static_cast<std::uint8_t>(a);
    r.binding = w.binding;
    r.reason = w.reason;
  } else if (a == 0 || w.ticks > r.wait_ticks) {
    r.axis = static_cast<std::uint8_t>(a);
    r.wait_ticks = w.ticks;
    r.T_init = static_cast<double>(w.T_init);  // the certificate's own T_init, bit for bit
    r.binding = cmpc::detail::tick0_verdict(sp, p, p.bounds, at_rest.surface_acc).binding;
  }
  return Status::Ok;
}
}  // namespace detail

// The certificate of `s` for a controller of formulation F in Scalar with horizon N, decided under
// s.start_policy and s.start_max_wait_s. Policy none: NotChecked, nothing computed.
template <typename F, typename Scalar, int N>
[[nodiscard]] Status certify_start(const LoopSettings& s, StartReport& out) {
  StartReport r;
  r.T_init = s.gait.T_init;
  if (s.start_policy == StartPolicy::None) {
    out = r;
    return Status::Ok;
  }
  bool impossible = false;
  for (int a = 0; a < 2; ++a) {
    const Status st = detail::certify_start_axis<Scalar, N, detail::CoupledOf<F>::value>(s, a, r, impossible);
    if (st != Status::Ok) return st;
  }
  const double dt = s.axis[0].horizon_time / N;
  r.wait_s = static_cast<double>(r.wait_ticks) * dt;
  if (impossible) {
    r.verdict = StartVerdict::Impossible;
    r.wait_ticks = 0;
    r.wait_s = 0.0;
    r.T_init = s.gait.T_init;
  } else if (r.wait_ticks == 0) {
    r.verdict = StartVerdict::Ready;
  } else if (s.start_policy == StartPolicy::Wait && r.wait_s <= s.start_max_wait_s + 1e-9 * dt) {
    r.verdict = StartVerdict::Wait;
  } else {
    r.verdict = StartVerdict::Refused;  // the wait it needs is reported; the stance stays configured
  }
  if (r.verdict != StartVerdict::Wait) r.T_init = s.gait.T_init;
  out = r;
  return Status::Ok;
}

}  // namespace cmpc::fw
