// The t = 0 feasibility limit of C1 (margins.hpp): the logarithm agrees with the bisection on core's
// closed-form b, core's own tick-0 check flips from feasible to infeasible across it, and a
// closed-loop margin run fails at t = 0 just above it and not at t = 0 just below, at any f.
#include <cmath>
#include <string>

#include "cmpc_sim/margins.hpp"

#include "sim_test_support.hpp"  // last: CppUTest redefines new

using namespace cmpc::sim;
using cmpc::Axis;
using cmpc::TailMode;

TEST_GROUP(InitialLimit) {
  void setup() override { sim_test::HostHeap::setup(); }
  void teardown() override { sim_test::HostHeap::teardown(); }
};

namespace {
// Relative step around the limit: far above the bisection's 1e-15 and the logarithm's rounding.
constexpr double kRel = 1e-6;

void check_flip(const SimConfig& c, Axis axis, TailMode tail, double limit) {
  CHECK(initial_tick_feasibility(c, axis, tail, limit * (1.0 - kRel)).feasible);
  CHECK_FALSE(initial_tick_feasibility(c, axis, tail, limit * (1.0 + kRel)).feasible);
}
}  // namespace

TEST(InitialLimit, LogarithmMatchesBisectionAndCoreFlipsAcrossIt) {
  const SimConfig c = load_config("", {});
  for (Axis axis : {Axis::X, Axis::Y}) {
    const InitialLimit l = initial_amplitude_limit(c, axis, TailMode::Hold);
    CHECK(l.feasible_at_zero);
    if (axis == Axis::Y && !l.limit) continue;  // y may have no limit; x must (checked below)
    CHECK(l.limit.has_value());
    CHECK(l.formula_limit.has_value());
    DOUBLES_EQUAL(*l.limit, *l.formula_limit, 1e-12);
    check_flip(c, axis, TailMode::Hold, *l.limit);
  }
  // The paper's x axis: the limit lies between the grid values 0.10 (passes) and 0.11 (fails).
  const InitialLimit x = initial_amplitude_limit(c, Axis::X, TailMode::Hold);
  CHECK(x.limit.has_value());
  CHECK(*x.limit > 0.10 && *x.limit < 0.11);
}

TEST(InitialLimit, TruncatedTailBisectionFlipsCoreCheck) {
  const SimConfig c = load_config("", {});
  const InitialLimit l = initial_amplitude_limit(c, Axis::X, TailMode::Truncated);
  CHECK_FALSE(l.formula_limit.has_value());  // no elementary inverse with the truncated tail
  CHECK(l.limit.has_value());
  check_flip(c, Axis::X, TailMode::Truncated, *l.limit);
}

TEST(InitialLimit, ClosedLoopFailsAtTickZeroExactlyAboveTheLimitAtAnyFrequency) {
  const SimConfig base = load_config("", {});
  const InitialLimit l = initial_amplitude_limit(base, Axis::X, TailMode::Hold);
  CHECK(l.limit.has_value());
  constexpr double kTwoPi = 6.283185307179586;
  for (double f : {0.3, 1.25, 2.5}) {
    const double w2 = (kTwoPi * f) * (kTwoPi * f);
    const RunOutcome above =
        run_margin_case(margin_run_config(base, 7, TailMode::Hold, Axis::X, *l.limit * (1.0 + 1e-4) / w2, f),
                        ControllerKind::Contingency, Axis::X);
    CHECK_FALSE(above.passed);
    DOUBLES_EQUAL(0.0, above.fail_time, 0.0);
    const RunOutcome below =
        run_margin_case(margin_run_config(base, 7, TailMode::Hold, Axis::X, *l.limit * (1.0 - 1e-4) / w2, f),
                        ControllerKind::Contingency, Axis::X);
    CHECK(below.passed || below.fail_time > 0.0);
  }
}

TEST(InitialLimit, LongerInitialStanceRaisesTheLimit) {
  // More of the horizon's weight on the initial box (lo = -d_x/2) lowers L, so b_u may grow.
  const SimConfig a = load_config("", {"gait.T_init=0.25"});
  const SimConfig b = load_config("", {"gait.T_init=0.35"});
  const InitialLimit la = initial_amplitude_limit(a, Axis::X, TailMode::Hold);
  const InitialLimit lb = initial_amplitude_limit(b, Axis::X, TailMode::Hold);
  CHECK(la.limit.has_value());
  CHECK(lb.L < la.L);
  CHECK(!lb.limit || *lb.limit > *la.limit);
}
