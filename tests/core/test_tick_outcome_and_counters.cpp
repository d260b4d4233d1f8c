// The tick outcome tells the four cases of contract section 8 apart, and the controller's counters
// count each of them, never go down and add up: ticks = hard solved + closed-form infeasible + hard
// solves that failed.
#include <cmath>
#include <cstdint>
#include <limits>

#include "cmpc/axis_controller.hpp"
#include "test_support.hpp"

#include <CppUTest/TestHarness.h>

namespace {

using Controller = cmpc::ContingencyAxisController<double, 100, 1>;
Controller controller;  // static storage: the solver workspace is a few kB

void configure(int max_iterations) {
  cmpc::SolverSettings<double> s;
  s.max_iterations = max_iterations;
  CHECK(controller.configure(cmpc_test::paper_params_x<double>(), cmpc::GaitParams<double>{}, cmpc::Axis::X, s) ==
        cmpc::Status::Ok);
}

void check_monotonic(const cmpc::AxisCounters& before, const cmpc::AxisCounters& after) {
  CHECK(after.ticks >= before.ticks);
  CHECK(after.bound_violations >= before.bound_violations);
  CHECK(after.non_finite_rejected >= before.non_finite_rejected);
  CHECK(after.closed_form_infeasible >= before.closed_form_infeasible);
  CHECK(after.solver_failures >= before.solver_failures);
  CHECK(after.iteration_cap_hits >= before.iteration_cap_hits);
  CHECK(after.centre_holds >= before.centre_holds);
}

}  // namespace

TEST_GROUP(TickOutcome){};

TEST(TickOutcome, NumericValuesAreFixed) {
  // Telemetry decoders rely on these numbers.
  LONGS_EQUAL(0, static_cast<int>(cmpc::TickOutcome::HardSolved));
  LONGS_EQUAL(1, static_cast<int>(cmpc::TickOutcome::InfeasibleFallback));
  LONGS_EQUAL(2, static_cast<int>(cmpc::TickOutcome::SolverFailedFallback));
  LONGS_EQUAL(3, static_cast<int>(cmpc::TickOutcome::CentreHeld));
}

TEST(TickOutcome, EachCaseIsToldApartAndCounted) {
  configure(0);
  const cmpc::AxisCounters start = controller.counters();
  cmpc::AxisMeasurement<double> m;
  cmpc::AxisTickOutput<double> out;

  // Nominal tick at rest.
  CHECK(controller.tick(0, m, out) == cmpc::Status::Ok);
  CHECK(out.outcome == cmpc::TickOutcome::HardSolved);
  CHECK(out.feasible());
  CHECK_FALSE(out.fallback());
  CHECK(out.hard_status == cmpc::SolveStatus::Optimal);

  // COM far outside every box: the closed form rules the hard QP out, the fallback solves.
  m.com = 3.0;
  CHECK(controller.tick(1, m, out) == cmpc::Status::Ok);
  CHECK(out.outcome == cmpc::TickOutcome::InfeasibleFallback);
  CHECK(out.fallback());
  CHECK(out.hard_status == cmpc::SolveStatus::Infeasible);
  CHECK(out.solve.status == cmpc::SolveStatus::Optimal);

  // Non-finite input: refused, counted, output untouched.
  const double zmp_before = out.zmp;
  m.com = std::numeric_limits<double>::quiet_NaN();
  CHECK(controller.tick(2, m, out) == cmpc::Status::NonFiniteInput);
  DOUBLES_EQUAL(zmp_before, out.zmp, 0.0);

  // a_k outside [a_min, a_max]: reported and counted, not clamped.
  m.com = 0.0;
  m.surface_acc = 0.5;
  CHECK(controller.tick(3, m, out) == cmpc::Status::Ok);
  CHECK(out.terms.bound_violation);

  const cmpc::AxisCounters& c = controller.counters();
  check_monotonic(start, c);
  LONGS_EQUAL(3, c.ticks - start.ticks);
  LONGS_EQUAL(1, c.non_finite_rejected - start.non_finite_rejected);
  LONGS_EQUAL(1, c.bound_violations - start.bound_violations);
  CHECK(c.closed_form_infeasible - start.closed_form_infeasible >= 1);
}

TEST(TickOutcome, IterationCapGivesSolverFailureWithHardStatusKept) {
  // One active-set change cannot solve the paper's tick with the COM moving: the hard solve (closed
  // form feasible) hits the cap. Its status must survive the fallback's solve.
  configure(1);
  const cmpc::AxisCounters start = controller.counters();
  cmpc::AxisMeasurement<double> m;
  m.com_vel = 0.03;
  cmpc::AxisTickOutput<double> out;
  CHECK(controller.tick(0, m, out) == cmpc::Status::Ok);
  CHECK(out.terms.feasibility.feasible);
  CHECK(out.fallback());
  CHECK(out.outcome == cmpc::TickOutcome::SolverFailedFallback || out.outcome == cmpc::TickOutcome::CentreHeld);
  CHECK(out.hard_status == cmpc::SolveStatus::IterationLimit);
  const cmpc::AxisCounters& c = controller.counters();
  check_monotonic(start, c);
  CHECK(c.iteration_cap_hits - start.iteration_cap_hits >= 1);
  CHECK(c.solver_failures - start.solver_failures >= c.iteration_cap_hits - start.iteration_cap_hits);
  if (out.outcome == cmpc::TickOutcome::CentreHeld) {
    LONGS_EQUAL(1, c.centre_holds - start.centre_holds);
    // The centre of slice 0's box.
    DOUBLES_EQUAL((controller.last_qp().lb(0) + controller.last_qp().ub(0)) / 2.0, out.zmp, 1e-15);
  }
}

TEST(TickOutcome, CountersAddUpOverARun) {
  // A run that visits every outcome: a sine disturbance, a COM pushed out for a while, and an
  // iteration cap low enough that some solves stop early. Tallies of the outcomes must match the
  // counters exactly.
  for (int cap : {0, 2, 5}) {
    configure(cap);
    const cmpc::AxisCounters start = controller.counters();
    std::uint64_t tally[4] = {0, 0, 0, 0};
    std::uint64_t hard_failed = 0, bound = 0;
    cmpc::AxisMeasurement<double> m;
    cmpc::AxisTickOutput<double> out;
    for (std::int64_t k = 0; k < 300; ++k) {
      const double t = static_cast<double>(k) * 0.01;
      m.surface_acc = 0.05 * std::sin(2.0 * t);
      m.com = (k >= 100 && k < 120) ? 0.3 : 0.01 * std::sin(3.0 * t);
      m.com_vel = 0.03 * std::cos(3.0 * t);
      const cmpc::AxisCounters before = controller.counters();
      CHECK(controller.tick(k, m, out) == cmpc::Status::Ok);
      check_monotonic(before, controller.counters());
      ++tally[static_cast<int>(out.outcome)];
      if (out.terms.feasibility.feasible && out.hard_status != cmpc::SolveStatus::Optimal) ++hard_failed;
      if (out.terms.bound_violation) ++bound;
      CHECK(out.feasible() == (out.outcome == cmpc::TickOutcome::HardSolved));
      CHECK(std::isfinite(out.zmp));
    }
    const cmpc::AxisCounters& c = controller.counters();
    LONGS_EQUAL(300, c.ticks - start.ticks);
    LONGS_EQUAL(bound, c.bound_violations - start.bound_violations);
    LONGS_EQUAL(tally[3], c.centre_holds - start.centre_holds);
    LONGS_EQUAL(300, tally[0] + (c.closed_form_infeasible - start.closed_form_infeasible) + hard_failed);
    CHECK(tally[1] + tally[2] + tally[3] > 0);  // the pushed COM forces fallbacks
    CHECK(c.solver_failures - start.solver_failures >= hard_failed);
    if (cap == 0) LONGS_EQUAL(0, c.iteration_cap_hits - start.iteration_cap_hits);
    if (cap == 2) CHECK(c.iteration_cap_hits - start.iteration_cap_hits > 0);
  }
}
