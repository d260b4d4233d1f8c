// The start certificate (core/include/cmpc/start_certificate.hpp, contract section 11) against brute
// force: core's own ContingencyMpc, configured with each candidate bound and initial stance,
// assembled at tick 0 (its check_feasibility decides), searched by an independent bisection over a
// fixed bracket and a linear scan over the initial stance. Over a grid of start states (DCM,
// a_0), initial stances, tails, axes and contingency lengths, in double and float:
// - every limit (a_max, a_min, symmetric amplitude) equals the brute-force bisection to kTol;
// - at the certified value tick 0 is feasible, just above it (kAbove) it is not;
// - "unlimited" is feasible at a bound far past any saturation, "none" infeasible at a_0;
// - the hold tail's logarithm equals the bisection to kLogTol;
// - the wait equals the first feasible initial stance of the scan, tick for tick.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>

#include "cmpc/start_certificate.hpp"
#include "test_support.hpp"

#include <CppUTest/TestHarness.h>

namespace {

using cmpc::Axis;
using cmpc::LimitKind;
using cmpc::TailMode;

constexpr int kN = 100;

template <typename T>
struct Tol;
template <>
struct Tol<double> {
  static constexpr double kTol = 1e-10;    // m/s^2, certificate vs brute-force bisection
  static constexpr double kAbove = 1e-9;   // relative step "just above" the certified value
  static constexpr double kLogTol = 1e-9;  // m/s^2, logarithm vs bisection
};
template <>
struct Tol<float> {
  static constexpr double kTol = 2e-5;
  static constexpr double kAbove = 1e-4;
  static constexpr double kLogTol = 2e-4;
};

template <typename T>
cmpc::AxisControllerParams<T> params(Axis axis, TailMode tail, T a_min, T a_max) {
  cmpc::AxisControllerParams<T> p = cmpc_test::paper_params_x<T>(tail);
  p.bounds.a_min = a_min;
  p.bounds.a_max = a_max;
  if (axis == Axis::Y) {
    p.bounds.j_min = T(-2);
    p.bounds.j_max = T(2);
  }
  return p;
}

// Core's tick-0 check with `p`, `gait` and the start state: the brute force's only oracle.
template <typename T, int n>
bool tick0_feasible(const cmpc::AxisControllerParams<T>& p, const cmpc::GaitParams<T>& gait, Axis axis,
                    const cmpc::StartState<T>& s) {
  static cmpc::ContingencyMpc<T, kN, n> mpc;  // static: its QP is large for a test's stack
  static cmpc::CondensedQp<T, kN> qp;
  if (mpc.configure(p, gait, axis) != cmpc::Status::Ok) return false;
  cmpc::AxisMeasurement<T> m;
  m.com = s.com;
  m.com_vel = s.com_vel;
  m.surface_acc = s.surface_acc;
  cmpc::TickTerms<T> terms;
  if (mpc.assemble(0, m, mpc.initial_zmp(), qp, terms) != cmpc::Status::Ok) return false;
  return terms.feasibility.feasible;
}

// The certificate at the suite's horizon (a name without a template comma, for CppUTest's macros).
template <typename T>
cmpc::Status certify(const cmpc::AxisControllerParams<T>& p, const cmpc::GaitParams<T>& gait, Axis axis, int n,
                     const cmpc::StartState<T>& s, cmpc::AxisStartCertificate<T>& c) {
  return cmpc::certify_axis_start<T, kN>(p, gait, axis, n, s, c);
}

enum class Which { AMax, AMin, Amp };

template <typename T>
cmpc::AxisControllerParams<T> with_value(cmpc::AxisControllerParams<T> p, Which w, T v) {
  if (w == Which::AMax) p.bounds.a_max = v;
  if (w == Which::AMin) p.bounds.a_min = v;
  if (w == Which::Amp) {
    p.bounds.a_min = -v;
    p.bounds.a_max = v;
  }
  return p;
}

template <typename T, int n>
void check_limit(const cmpc::AxisControllerParams<T>& p, const cmpc::GaitParams<T>& gait, Axis axis,
                 const cmpc::StartState<T>& s, Which w, const cmpc::BoundLimit<T>& lim, const std::string& what) {
  const T a0 = s.surface_acc;
  const T dir = w == Which::AMin ? T(-1) : T(1);
  const T start = w == Which::Amp ? std::fabs(a0) : a0;
  const auto ok = [&](T v) { return tick0_feasible<T, n>(with_value(p, w, v), gait, axis, s); };
  if (!ok(start)) {
    CHECK_TEXT(lim.kind == LimitKind::None, (what + ": brute force infeasible at a_0").c_str());
    return;
  }
  // Far past any saturation: 10 m/s^2 beyond (j T_c is at most 2 m/s^2 here).
  const T far = start + dir * T(10);
  if (ok(far)) {
    CHECK_TEXT(lim.kind == LimitKind::Unlimited, (what + ": brute force carries every value").c_str());
    return;
  }
  CHECK_TEXT(lim.kind == LimitKind::Limited, (what + ": brute force finds a limit").c_str());
  T lo = start, hi = far;
  for (int it = 0; it < 80; ++it) {
    const T mid = (lo + hi) / T(2);
    (ok(mid) ? lo : hi) = mid;
  }
  char buf[256];
  std::snprintf(buf, sizeof buf, "%s: certificate %.12g, brute force %.12g", what.c_str(), double(lim.value),
                double(lo));
  DOUBLES_EQUAL_TEXT(double(lo), double(lim.value), Tol<T>::kTol, buf);
  CHECK_TEXT(ok(lim.value), (std::string(buf) + ": infeasible at the certified value").c_str());
  const T above = lim.value + dir * T(Tol<T>::kAbove) * (T(1) + std::fabs(lim.value));
  CHECK_TEXT(!ok(above), (std::string(buf) + ": feasible just above the certified value").c_str());
  if (lim.has_closed_form) DOUBLES_EQUAL_TEXT(double(lim.value), double(lim.closed_form), Tol<T>::kLogTol, buf);
}

template <typename T, int n>
void check_wait(const cmpc::AxisControllerParams<T>& p, const cmpc::GaitParams<T>& gait, Axis axis,
                const cmpc::StartState<T>& s, const cmpc::StartWait<T>& w, const std::string& what) {
  const T dt = p.horizon_time / T(kN);
  int first = -1;
  for (int m = 0; m <= kN + 1 && first < 0; ++m) {
    cmpc::GaitParams<T> g = gait;
    g.T_init = gait.T_init + T(m) * dt;
    if (tick0_feasible<T, n>(p, g, axis, s)) first = m;
  }
  if (first < 0) {
    CHECK_TEXT(w.kind == cmpc::WaitKind::Impossible, (what + ": no stance works, certificate says one does").c_str());
    return;
  }
  CHECK_TEXT(w.kind != cmpc::WaitKind::Impossible, (what + ": certificate says impossible").c_str());
  LONGS_EQUAL_TEXT(first, w.ticks, what.c_str());
  CHECK_TEXT((first == 0) == (w.kind == cmpc::WaitKind::Ready), what.c_str());
}

template <typename T, int n>
int run_grid(TailMode tail, Axis axis) {
  int cases = 0;
  const double xis[] = {0.0, 0.004, -0.006};  // m of DCM (the COM offset carries it)
  const double a0s[] = {0.0, 0.15, -0.3};     // m/s^2
  const double inits[] = {0.05, 0.25, 0.4};   // s
  const double bounds[][2] = {{-0.04, 0.04}, {-0.5, 0.5}, {-0.75, 0.2}};
  int state = 0;
  for (double xi : xis)
    for (double a0 : a0s)
        for (double T_init : inits)
          for (const auto& b : bounds) {
            const double vel = (state++ % 2) ? 0.03 : 0.0;  // m/s: every other state moves
            cmpc::StartState<T> s;
            s.com_vel = T(vel);
            s.com = T(xi) - T(vel) / std::sqrt(T(9.81) / T(0.26));
            s.surface_acc = T(a0);
            cmpc::GaitParams<T> gait;
            gait.T_init = T(T_init);
            const auto p = params<T>(axis, tail, T(b[0]) + T(a0 < 0 ? a0 : 0), T(b[1]) + T(a0 > 0 ? a0 : 0));
            cmpc::AxisStartCertificate<T> c;
            CHECK(certify(p, gait, axis, n, s, c) == cmpc::Status::Ok);
            char what[200];
            std::snprintf(what, sizeof what, "%s %s axis %s n %d xi %g v %g a0 %g T_init %g bounds [%g, %g]",
                          sizeof(T) == 8 ? "double" : "float", to_string(tail), axis == Axis::X ? "x" : "y", n, xi,
                          vel, a0, T_init, double(p.bounds.a_min), double(p.bounds.a_max));
            CHECK_TEXT((c.verdict.feasible == tick0_feasible<T, n>(p, gait, axis, s)), what);
            check_limit<T, n>(p, gait, axis, s, Which::AMax, c.a_max, std::string(what) + " a_max");
            check_limit<T, n>(p, gait, axis, s, Which::AMin, c.a_min, std::string(what) + " a_min");
            check_limit<T, n>(p, gait, axis, s, Which::Amp, c.amplitude, std::string(what) + " amplitude");
            check_wait<T, n>(p, gait, axis, s, c.wait, std::string(what) + " wait");
            ++cases;
          }
  return cases;
}

template <typename T>
void run_all() {
  for (TailMode tail : {TailMode::Hold, TailMode::Truncated})
    for (Axis axis : {Axis::X, Axis::Y}) {
      CHECK((run_grid<T, 1>(tail, axis) > 0));
      CHECK((run_grid<T, 2>(tail, axis) > 0));
    }
}

}  // namespace

TEST_GROUP(StartCertificate){};

TEST(StartCertificate, MatchesBruteForceDouble) { run_all<double>(); }
TEST(StartCertificate, MatchesBruteForceFloat) { run_all<float>(); }

// The paper's x axis with the stated T_init = 0.25 s: the limit lies between the grid's 0.10 and
// 0.11 m/s^2 (results/report.md, "The t = 0 feasibility limit of C1"), the upper condition binds,
// and the paper's random bounds (0.5 m/s^2) need a wait, which the certificate finds.
TEST(StartCertificate, PaperXAxisLimitAndWait) {
  const auto p = params<double>(Axis::X, TailMode::Hold, -0.5, 0.5);
  cmpc::GaitParams<double> gait;
  cmpc::AxisStartCertificate<double> c;
  CHECK(certify(p, gait, Axis::X, 1, cmpc::StartState<double>{}, c) == cmpc::Status::Ok);
  CHECK(c.amplitude.kind == LimitKind::Limited);
  CHECK(c.amplitude.value > 0.10 && c.amplitude.value < 0.11);
  CHECK(c.amplitude.binding == cmpc::StartCondition::Upper);
  CHECK_FALSE(c.verdict.feasible);
  CHECK(c.wait.kind == cmpc::WaitKind::Wait);
  CHECK(c.wait.ticks > 0);
  CHECK(c.wait.T_init < 0.4 + 1e-12);  // the report: from T_init = 0.4 s there is no limit on x
}

// None exists: a DCM beyond the reach of any stance (start state), and a jerk bound whose
// envelope saturates above what the full double stance carries (bounds).
TEST(StartCertificate, ImpossibleSaysWhy) {
  cmpc::GaitParams<double> gait;
  cmpc::StartState<double> far;
  far.com = 0.05;  // 5 cm ahead of feet that are 2 cm long
  auto p = params<double>(Axis::X, TailMode::Hold, -0.04, 0.04);
  cmpc::AxisStartCertificate<double> c;
  CHECK(certify(p, gait, Axis::X, 1, far, c) == cmpc::Status::Ok);
  CHECK(c.wait.kind == cmpc::WaitKind::Impossible);
  CHECK(c.wait.reason == cmpc::ImpossibleReason::StartState);
  CHECK(c.amplitude.kind == LimitKind::None);
  p.bounds.j_min = -8.0;
  p.bounds.j_max = 8.0;
  p.bounds.a_min = -3.0;
  p.bounds.a_max = 3.0;
  CHECK(certify(p, gait, Axis::X, 1, cmpc::StartState<double>{}, c) == cmpc::Status::Ok);
  CHECK(c.wait.kind == cmpc::WaitKind::Impossible);
  CHECK(c.wait.reason == cmpc::ImpossibleReason::Bounds);
  CHECK(c.wait.binding != cmpc::StartCondition::None);
}

// A restart is a start re-anchored at the feet: standing at rest over feet at x = 0.35 m with the
// surface at rest gives the start's own certificate (hold tail: translation invariant to rounding).
TEST(StartCertificate, RestartReanchorsAtTheFeet) {
  const auto p = params<double>(Axis::X, TailMode::Hold, -0.5, 0.5);
  cmpc::GaitParams<double> gait;
  cmpc::AxisStartCertificate<double> start, restart;
  CHECK(certify(p, gait, Axis::X, 1, cmpc::StartState<double>{}, start) ==
        cmpc::Status::Ok);
  const auto s = cmpc::restart_state(0.35, 0.0, 0.0, 0.35);
  CHECK(certify(p, gait, Axis::X, 1, s, restart) == cmpc::Status::Ok);
  DOUBLES_EQUAL(start.amplitude.value, restart.amplitude.value, 1e-12);
  LONGS_EQUAL(start.wait.ticks, restart.wait.ticks);
  // Moving backwards at 3 cm/s leaves b_u less room (the upper condition binds at rest).
  const auto moving = cmpc::restart_state(0.35, -0.03, 0.0, 0.35);
  CHECK(certify(p, gait, Axis::X, 1, moving, restart) == cmpc::Status::Ok);
  CHECK(restart.amplitude.kind != LimitKind::Limited || restart.amplitude.value < start.amplitude.value);
}

TEST(StartCertificate, RejectsBadInput) {
  auto p = params<double>(Axis::X, TailMode::Hold, 0.5, -0.5);
  cmpc::GaitParams<double> gait;
  cmpc::AxisStartCertificate<double> c;
  CHECK(certify(p, gait, Axis::X, 1, cmpc::StartState<double>{}, c) ==
        cmpc::Status::InvalidBounds);
  p = params<double>(Axis::X, TailMode::Hold, -0.5, 0.5);
  CHECK(certify(p, gait, Axis::X, 0, cmpc::StartState<double>{}, c) ==
        cmpc::Status::InvalidHorizon);
  cmpc::StartState<double> nan;
  nan.com = std::nan("");
  CHECK(certify(p, gait, Axis::X, 1, nan, c) == cmpc::Status::NonFiniteInput);
}
