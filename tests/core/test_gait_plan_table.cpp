// The paper's footstep plan and ZMP boxes (contract section 5), written out by hand as a table
// and compared with ZmpRegionPlan and with the boxes the controller assembles, at every slice
// boundary t = k * 0.01 s, k = 0..200 (past the 7 simulated steps: plan_end = continue).
//
// Hand derivation from the defaults (s_x = 0.05, s_y = 0.10, d = 0.02, T_init = 0.25, T_ss = 0.10,
// T_ds = 0.05, right foot first): the initial double stance is k in [0, 25) with the hull of both
// feet; step s starts at k = 25 + 15 (s - 1) with 10 slices of single stance on the foot that
// landed at step s - 1 (step 0: left foot at (0, +0.05)) and 5 slices of double stance whose box
// centre moves linearly to the foot that lands at step s, (0.05 s, -0.05) for odd s (right foot),
// (0.05 s, +0.05) for even s (left foot).
//
// Tolerance: 1e-12 m in double, 1e-6 m in float (box edges are sums of a few quantities of ~0.1 m);
// phase fractions 50 times that.
#include <cmath>
#include <cstdint>
#include <string>

#include "cmpc/mpc_formulation.hpp"
#include "cmpc/zmp_region_plan.hpp"
#include "test_support.hpp"

#include <CppUTest/TestHarness.h>

namespace {

using cmpc::Axis;
using cmpc::StancePhase;

// One phase of the plan over slices [k_begin, k_end): the box centre moves linearly from
// (x0, y0) at k_begin to (x1, y1) at k_end; half sizes hx, hy.
struct PhaseRow {
  int k_begin, k_end;
  StancePhase phase;
  int step;
  double x0, y0, x1, y1;
  double hx, hy;
};

constexpr double kHalf = 0.01;
constexpr StancePhase Init = StancePhase::InitialDouble;
constexpr StancePhase SS = StancePhase::Single;
constexpr StancePhase DS = StancePhase::Double;
constexpr StancePhase Final = StancePhase::Final;

// The paper's gait, right foot first.
const PhaseRow kPaperTimeline[] = {
    {0, 25, Init, 0, 0.00, 0.00, 0.00, 0.00, kHalf, 0.06},  // hull of both feet
    {25, 35, SS, 1, 0.00, +0.05, 0.00, +0.05, kHalf, kHalf},  // on the left foot, right swings
    {35, 40, DS, 1, 0.00, +0.05, 0.05, -0.05, kHalf, kHalf},  // to right foot of step 1
    {40, 50, SS, 2, 0.05, -0.05, 0.05, -0.05, kHalf, kHalf},
    {50, 55, DS, 2, 0.05, -0.05, 0.10, +0.05, kHalf, kHalf},
    {55, 65, SS, 3, 0.10, +0.05, 0.10, +0.05, kHalf, kHalf},
    {65, 70, DS, 3, 0.10, +0.05, 0.15, -0.05, kHalf, kHalf},
    {70, 80, SS, 4, 0.15, -0.05, 0.15, -0.05, kHalf, kHalf},
    {80, 85, DS, 4, 0.15, -0.05, 0.20, +0.05, kHalf, kHalf},
    {85, 95, SS, 5, 0.20, +0.05, 0.20, +0.05, kHalf, kHalf},
    {95, 100, DS, 5, 0.20, +0.05, 0.25, -0.05, kHalf, kHalf},
    {100, 110, SS, 6, 0.25, -0.05, 0.25, -0.05, kHalf, kHalf},
    {110, 115, DS, 6, 0.25, -0.05, 0.30, +0.05, kHalf, kHalf},
    {115, 125, SS, 7, 0.30, +0.05, 0.30, +0.05, kHalf, kHalf},
    {125, 130, DS, 7, 0.30, +0.05, 0.35, -0.05, kHalf, kHalf},  // last simulated step ends 1.3 s
    {130, 140, SS, 8, 0.35, -0.05, 0.35, -0.05, kHalf, kHalf},  // plan_end = continue from here
    {140, 145, DS, 8, 0.35, -0.05, 0.40, +0.05, kHalf, kHalf},
    {145, 155, SS, 9, 0.40, +0.05, 0.40, +0.05, kHalf, kHalf},
    {155, 160, DS, 9, 0.40, +0.05, 0.45, -0.05, kHalf, kHalf},
    {160, 170, SS, 10, 0.45, -0.05, 0.45, -0.05, kHalf, kHalf},
    {170, 175, DS, 10, 0.45, -0.05, 0.50, +0.05, kHalf, kHalf},
    {175, 185, SS, 11, 0.50, +0.05, 0.50, +0.05, kHalf, kHalf},
    {185, 190, DS, 11, 0.50, +0.05, 0.55, -0.05, kHalf, kHalf},
    {190, 200, SS, 12, 0.55, -0.05, 0.55, -0.05, kHalf, kHalf},
    {200, 205, DS, 12, 0.55, -0.05, 0.60, +0.05, kHalf, kHalf},
};

// InitRegion::Moving: a foot-sized box from the feet's midpoint (0, 0) to the left foot.
const PhaseRow kMovingInit = {0, 25, Init, 0, 0.00, 0.00, 0.00, +0.05, kHalf, kHalf};
// PlanEnd::Stop after 7 steps: the hull of the last two feet, (0.30, +0.05) and (0.35, -0.05).
const PhaseRow kStopFinal = {130, 1000, Final, 7, 0.325, 0.00, 0.325, 0.00, 0.035, 0.06};

// Explicit values at phase boundaries and interior points, read off the derivation above.
struct BoxPoint {
  int k;
  StancePhase phase;
  int step;
  double fraction;
  double x_lo, x_hi, y_lo, y_hi;
};
const BoxPoint kPaperPoints[] = {
    {0, Init, 0, 0.00, -0.01, 0.01, -0.06, 0.06},
    {12, Init, 0, 0.48, -0.01, 0.01, -0.06, 0.06},
    {24, Init, 0, 0.96, -0.01, 0.01, -0.06, 0.06},
    {25, SS, 1, 0.0, -0.01, 0.01, 0.04, 0.06},  // hull -> left foot: the only jump
    {30, SS, 1, 0.0, -0.01, 0.01, 0.04, 0.06},
    {34, SS, 1, 0.0, -0.01, 0.01, 0.04, 0.06},
    {35, DS, 1, 0.0, -0.01, 0.01, 0.04, 0.06},
    {36, DS, 1, 0.2, 0.00, 0.02, 0.02, 0.04},
    {37, DS, 1, 0.4, 0.01, 0.03, 0.00, 0.02},
    {38, DS, 1, 0.6, 0.02, 0.04, -0.02, 0.00},
    {39, DS, 1, 0.8, 0.03, 0.05, -0.04, -0.02},
    {40, SS, 2, 0.0, 0.04, 0.06, -0.06, -0.04},
    {45, SS, 2, 0.0, 0.04, 0.06, -0.06, -0.04},
    {49, SS, 2, 0.0, 0.04, 0.06, -0.06, -0.04},
    {50, DS, 2, 0.0, 0.04, 0.06, -0.06, -0.04},
    {52, DS, 2, 0.4, 0.06, 0.08, -0.02, 0.00},
    {54, DS, 2, 0.8, 0.08, 0.10, 0.02, 0.04},
    {55, SS, 3, 0.0, 0.09, 0.11, 0.04, 0.06},
    {64, SS, 3, 0.0, 0.09, 0.11, 0.04, 0.06},
    {67, DS, 3, 0.4, 0.11, 0.13, 0.00, 0.02},
    {70, SS, 4, 0.0, 0.14, 0.16, -0.06, -0.04},
    {115, SS, 7, 0.0, 0.29, 0.31, 0.04, 0.06},
    {125, DS, 7, 0.0, 0.29, 0.31, 0.04, 0.06},
    {127, DS, 7, 0.4, 0.31, 0.33, 0.00, 0.02},
    {129, DS, 7, 0.8, 0.33, 0.35, -0.04, -0.02},
    {130, SS, 8, 0.0, 0.34, 0.36, -0.06, -0.04},
    {143, DS, 8, 0.6, 0.37, 0.39, 0.00, 0.02},
    {145, SS, 9, 0.0, 0.39, 0.41, 0.04, 0.06},
    {199, SS, 12, 0.0, 0.54, 0.56, -0.06, -0.04},
    {200, DS, 12, 0.0, 0.54, 0.56, -0.06, -0.04},
};

struct Box {
  double x_lo, x_hi, y_lo, y_hi;
};

double fraction_in(const PhaseRow& row, int k) {
  return double(k - row.k_begin) / double(row.k_end - row.k_begin);
}

Box box_of(const PhaseRow& row, int k) {
  const double f = fraction_in(row, k);
  const double cx = row.x0 + (row.x1 - row.x0) * f, cy = row.y0 + (row.y1 - row.y0) * f;
  return Box{cx - row.hx, cx + row.hx, cy - row.hy, cy + row.hy};
}

const PhaseRow& row_at(int k) {
  for (const PhaseRow& row : kPaperTimeline)
    if (k >= row.k_begin && k < row.k_end) return row;
  FAIL(("no timeline row for k = " + std::to_string(k)).c_str());
  return kPaperTimeline[0];
}

// The time of slice k exactly as the controller computes it: k * (T_c / N).
template <typename T>
T slice_time(int k) {
  return T(k) * (T(1) / T(100));
}

template <typename T>
cmpc::ZmpRegionPlan<T> configured_plan(const cmpc::GaitParams<T>& gait) {
  cmpc::ZmpRegionPlan<T> plan;
  CHECK(plan.configure(gait) == cmpc::Status::Ok);
  return plan;
}

template <typename T>
void check_box(const cmpc::ZmpRegionPlan<T>& plan, int k, const Box& want, double tol) {
  const cmpc::Interval<T> x = plan.region(slice_time<T>(k), Axis::X);
  const cmpc::Interval<T> y = plan.region(slice_time<T>(k), Axis::Y);
  const std::string at = "k = " + std::to_string(k);
  DOUBLES_EQUAL_TEXT(want.x_lo, double(x.lo), tol, at.c_str());
  DOUBLES_EQUAL_TEXT(want.x_hi, double(x.hi), tol, at.c_str());
  DOUBLES_EQUAL_TEXT(want.y_lo, double(y.lo), tol, at.c_str());
  DOUBLES_EQUAL_TEXT(want.y_hi, double(y.hi), tol, at.c_str());
}

template <typename T>
void check_phase(const cmpc::ZmpRegionPlan<T>& plan, int k, StancePhase phase, int step,
                 double fraction, double tol) {
  const cmpc::GaitPhase<T> p = plan.phase(slice_time<T>(k));
  const std::string at = "k = " + std::to_string(k);
  CHECK_TEXT(p.phase == phase, at.c_str());
  LONGS_EQUAL_TEXT(step, p.step, at.c_str());
  // The fraction is (t - phase start) / T_ds: rounding of t (up to 2 s) is amplified by 1 / T_ds.
  const double fraction_tol = 50 * tol;
  if (phase == Init || phase == DS)
    DOUBLES_EQUAL_TEXT(fraction, double(p.fraction), fraction_tol, at.c_str());
}

template <typename T>
void check_paper_timeline(double tol) {
  const auto plan = configured_plan(cmpc::GaitParams<T>{});
  DOUBLES_EQUAL(1.3, double(plan.walk_duration()), tol);
  for (int k = 0; k <= 200; ++k) {
    const PhaseRow& row = row_at(k);
    check_phase(plan, k, row.phase, row.step, fraction_in(row, k), tol);
    check_box(plan, k, box_of(row, k), tol);
  }
  for (const BoxPoint& p : kPaperPoints) {
    check_phase(plan, p.k, p.phase, p.step, p.fraction, tol);
    check_box(plan, p.k, Box{p.x_lo, p.x_hi, p.y_lo, p.y_hi}, tol);
  }
}

// The controller asks for slice i of tick k at (k + i) dt: its boxes over two ticks, 0 and 101,
// cover slices 0..200.
template <typename T>
void check_assembled_boxes(double tol) {
  for (Axis axis : {Axis::X, Axis::Y}) {
    cmpc::ContingencyMpc<T, 100, 1> c1;
    CHECK(c1.configure(cmpc_test::paper_params_x<T>(), cmpc::GaitParams<T>{}, axis) == cmpc::Status::Ok);
    for (std::int64_t tick : {std::int64_t(0), std::int64_t(101)}) {
      cmpc::CondensedQp<T, 100> qp;
      cmpc::TickTerms<T> terms;
      CHECK(c1.assemble(tick, cmpc::AxisMeasurement<T>{}, T(0), qp, terms) == cmpc::Status::Ok);
      for (int i = 0; i < 100; ++i) {
        const int k = int(tick) + i;
        const Box want = box_of(row_at(k), k);
        DOUBLES_EQUAL(axis == Axis::X ? want.x_lo : want.y_lo, double(qp.lb(i)), tol);
        DOUBLES_EQUAL(axis == Axis::X ? want.x_hi : want.y_hi, double(qp.ub(i)), tol);
      }
    }
    // z_prev at tick 0 is the region centre at t = 0 (contract section 6): the hull's centre.
    DOUBLES_EQUAL(0.0, double(c1.initial_zmp()), tol);
  }
}

}  // namespace

TEST_GROUP(GaitPlanTable){};

TEST(GaitPlanTable, PaperGaitMatchesTheHandTableDouble) { check_paper_timeline<double>(1e-12); }
TEST(GaitPlanTable, PaperGaitMatchesTheHandTableFloat) { check_paper_timeline<float>(1e-6); }
TEST(GaitPlanTable, ControllerBoxesFollowTheSliceStartTimesDouble) { check_assembled_boxes<double>(1e-12); }
TEST(GaitPlanTable, ControllerBoxesFollowTheSliceStartTimesFloat) { check_assembled_boxes<float>(1e-6); }

TEST(GaitPlanTable, FootLandingsAlternateFromTheRightFoot) {
  const auto plan = configured_plan(cmpc::GaitParams<double>{});
  const double want_y[] = {+0.05, -0.05, +0.05, -0.05, +0.05, -0.05, +0.05, -0.05};
  for (int s = 0; s < 8; ++s) {
    DOUBLES_EQUAL(0.05 * s, plan.landing(s, Axis::X), 1e-15);
    DOUBLES_EQUAL(want_y[s], plan.landing(s, Axis::Y), 1e-15);
  }
}

template <typename T>
void check_moving_init(double tol) {
  cmpc::GaitParams<T> gait;
  gait.init_region = cmpc::InitRegion::Moving;
  const auto plan = configured_plan(gait);
  for (int k = 0; k < 25; ++k) {
    check_phase(plan, k, Init, 0, double(k) / 25.0, tol);
    check_box(plan, k, box_of(kMovingInit, k), tol);
  }
  check_box(plan, 0, Box{-0.01, 0.01, -0.01, 0.01}, tol);   // foot-sized, at the midpoint
  check_box(plan, 10, Box{-0.01, 0.01, 0.01, 0.03}, tol);   // 40 % of the way to the left foot
  check_box(plan, 20, Box{-0.01, 0.01, 0.03, 0.05}, tol);
  check_box(plan, 24, Box{-0.01, 0.01, 0.038, 0.058}, tol);
  // From the first step on it is the default plan.
  for (int k = 25; k <= 200; ++k) check_box(plan, k, box_of(row_at(k), k), tol);
}

TEST(GaitPlanTable, MovingInitialRegionGoesFromMidpointToStanceFootDouble) { check_moving_init<double>(1e-12); }
TEST(GaitPlanTable, MovingInitialRegionGoesFromMidpointToStanceFootFloat) { check_moving_init<float>(1e-6); }

template <typename T>
void check_stop(double tol) {
  cmpc::GaitParams<T> gait;
  gait.plan_end = cmpc::PlanEnd::Stop;
  const auto plan = configured_plan(gait);
  for (int k = 0; k < 130; ++k) {
    const PhaseRow& row = row_at(k);
    check_phase(plan, k, row.phase, row.step, fraction_in(row, k), tol);
    check_box(plan, k, box_of(row, k), tol);
  }
  for (int k = 130; k <= 200; ++k) {
    check_phase(plan, k, Final, 7, 0.0, tol);
    check_box(plan, k, box_of(kStopFinal, k), tol);
  }
  check_box(plan, 130, Box{0.29, 0.36, -0.06, 0.06}, tol);
  check_box(plan, 1000, Box{0.29, 0.36, -0.06, 0.06}, tol);  // t = 10 s: still standing there
  check_box(plan, 129, Box{0.33, 0.35, -0.04, -0.02}, tol);  // last double stance, 80 %
}

TEST(GaitPlanTable, StopPlanEndsInTheHullOfTheLastTwoFeetDouble) { check_stop<double>(1e-12); }
TEST(GaitPlanTable, StopPlanEndsInTheHullOfTheLastTwoFeetFloat) { check_stop<float>(1e-6); }

// Left foot first is the mirror image in y of right foot first; x is unchanged.
template <typename T>
void check_left_first(double tol) {
  for (cmpc::InitRegion init : {cmpc::InitRegion::Hull, cmpc::InitRegion::Moving}) {
    cmpc::GaitParams<T> gait;
    gait.first = cmpc::Foot::Left;
    gait.init_region = init;
    const auto plan = configured_plan(gait);
    for (int k = 0; k <= 200; ++k) {
      const PhaseRow& row = (init == cmpc::InitRegion::Moving && k < 25) ? kMovingInit : row_at(k);
      const Box right_first = box_of(row, k);
      check_box(plan, k, Box{right_first.x_lo, right_first.x_hi, -right_first.y_hi, -right_first.y_lo}, tol);
    }
  }
  cmpc::GaitParams<T> gait;
  gait.first = cmpc::Foot::Left;
  const auto plan = configured_plan(gait);
  check_box(plan, 25, Box{-0.01, 0.01, -0.06, -0.04}, tol);  // standing on the right foot
  check_box(plan, 37, Box{0.01, 0.03, -0.02, 0.00}, tol);
  check_box(plan, 40, Box{0.04, 0.06, 0.04, 0.06}, tol);     // left foot of step 1
  DOUBLES_EQUAL(-0.05, double(plan.landing(0, Axis::Y)), tol);
  DOUBLES_EQUAL(+0.05, double(plan.landing(1, Axis::Y)), tol);
  DOUBLES_EQUAL(-0.05, double(plan.landing(2, Axis::Y)), tol);
}

TEST(GaitPlanTable, LeftFootFirstMirrorsTheTableInYDouble) { check_left_first<double>(1e-12); }
TEST(GaitPlanTable, LeftFootFirstMirrorsTheTableInYFloat) { check_left_first<float>(1e-6); }
