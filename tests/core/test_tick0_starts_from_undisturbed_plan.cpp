// reset() (and so configure()) solves the undisturbed plan, the CoM at rest over the first region's
// centre on a still surface, so that tick 0 warm-starts from its active set: at rest tick 0 is
// that plan (no active-set change), disturbed it commands what a cold start commands, and
// StartFrom::Cold keeps the cold tick 0.
#include <cmath>

#include "cmpc/axis_controller.hpp"
#include "test_support.hpp"

#include <CppUTest/TestHarness.h>

namespace {

constexpr int kN = 100;
// Static storage: each controller holds a solver workspace of about 24 kB.
cmpc::ContingencyAxisController<double, kN> c1_primed, c1_cold;
cmpc::RegularAxisController<double, kN> c2_primed, c2_cold;

// The same optimum from two starts: the commands agree to a few ulps of the region's size.
constexpr double kSameCommand = 1e-12;  // m

template <typename Ctrl>
void configure(Ctrl& c, cmpc::Axis axis) {
  CHECK(c.configure(cmpc_test::paper_params_x<double>(), cmpc::GaitParams<double>{}, axis) == cmpc::Status::Ok);
}

template <typename Ctrl>
void check_tick0(Ctrl& primed, Ctrl& cold, cmpc::Axis axis, const char* what) {
  configure(primed, axis);
  configure(cold, axis);
  cold.reset(cmpc::StartFrom::Cold);
  cmpc::AxisMeasurement<double> rest;
  rest.com = primed.formulation().initial_zmp();
  cmpc::AxisTickOutput<double> a, b;
  CHECK(primed.tick(0, rest, a) == cmpc::Status::Ok);
  CHECK(cold.tick(0, rest, b) == cmpc::Status::Ok);
  CHECK_TEXT(a.solve.status == cmpc::SolveStatus::Optimal && b.solve.status == cmpc::SolveStatus::Optimal, what);
  LONGS_EQUAL_TEXT(0, a.solve.iterations, what);  // the start-up plan is tick 0's optimum
  CHECK_TEXT(b.solve.iterations > 0, what);        // which a cold start has to find
  DOUBLES_EQUAL(b.zmp, a.zmp, kSameCommand);

  // Disturbed (CoM 2 cm off, moving, surface accelerating): a guess only, the same optimum.
  for (const double offset : {-0.02, 0.02}) {
    primed.reset();
    cold.reset(cmpc::StartFrom::Cold);
    cmpc::AxisMeasurement<double> m = rest;
    m.com += offset;
    m.com_vel = 0.05;
    m.surface_acc = 0.02;
    CHECK(primed.tick(0, m, a) == cmpc::Status::Ok);
    CHECK(cold.tick(0, m, b) == cmpc::Status::Ok);
    CHECK_TEXT(a.solve.status == b.solve.status, what);
    CHECK_TEXT(a.outcome == b.outcome, what);
    DOUBLES_EQUAL(b.zmp, a.zmp, kSameCommand);
  }
}

}  // namespace

TEST_GROUP(Tick0StartPlan){};

TEST(Tick0StartPlan, ContingencyBothAxes) {
  check_tick0(c1_primed, c1_cold, cmpc::Axis::X, "C1 x");
  check_tick0(c1_primed, c1_cold, cmpc::Axis::Y, "C1 y");
}

TEST(Tick0StartPlan, RegularBothAxes) {
  check_tick0(c2_primed, c2_cold, cmpc::Axis::X, "C2 x");
  check_tick0(c2_primed, c2_cold, cmpc::Axis::Y, "C2 y");
}

// After a run the default reset() plans tick 0 again (the warm start of the run is dropped).
TEST(Tick0StartPlan, ResetPlansAgainAfterARun) {
  configure(c1_primed, cmpc::Axis::X);
  cmpc::AxisMeasurement<double> rest;
  rest.com = c1_primed.formulation().initial_zmp();
  cmpc::AxisTickOutput<double> out;
  for (int k = 0; k < 20; ++k) CHECK(c1_primed.tick(k, rest, out) == cmpc::Status::Ok);
  c1_primed.reset();
  CHECK(c1_primed.tick(0, rest, out) == cmpc::Status::Ok);
  CHECK(out.solve.status == cmpc::SolveStatus::Optimal);
  LONGS_EQUAL(0, out.solve.iterations);
}
