// The footstep queue (contract section 12): the straight-walk planner through the queue gives
// section 5's regions bit for bit; each re-plan rule and refusal; standing past the last step; a
// turned foot's box; a randomized run of re-plans and advances whose regions never leave the feet
// in contact; the controller's warm start across a re-plan.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>

#include "cmpc/axis_controller.hpp"
#include "cmpc/footstep_queue.hpp"
#include "cmpc/replan_check.hpp"
#include "cmpc/straight_walk_planner.hpp"
#include "test_support.hpp"

#include <CppUTest/TestHarness.h>

namespace {

using cmpc::Axis;
using cmpc::Foot;
using cmpc::FootBox;
using cmpc::Footstep;
using cmpc::PlanStatus;
using Queue = cmpc::FootstepQueue<double>;
using Plan = cmpc::FootstepPlan<double>;

template <typename T>
bool same_bits(T a, T b) {
  return std::memcmp(&a, &b, sizeof(T)) == 0;
}

// A random gait of the ranges tools/qp draws.
cmpc::GaitParams<double> random_gait(cmpc_test::Random& r) {
  cmpc::GaitParams<double> g;
  g.s_x = r.uniform(0.0, 0.12);
  g.s_y = r.uniform(0.04, 0.2);
  g.d_x = r.log_uniform(0.004, 0.06);
  g.d_y = r.log_uniform(0.004, 0.06);
  g.steps = r.integer(1, 10);
  g.T_ss = r.uniform(0.05, 0.3);
  g.T_ds = r.chance(0.15) ? 0.0 : r.uniform(0.02, 0.15);
  g.T_init = r.chance(0.1) ? 0.0 : r.uniform(0.05, 0.5);
  g.init_region = r.chance(0.7) ? cmpc::InitRegion::Hull : cmpc::InitRegion::Moving;
  g.plan_end = r.chance(0.6) ? cmpc::PlanEnd::Continue : cmpc::PlanEnd::Stop;
  g.first = r.chance(0.5) ? Foot::Right : Foot::Left;
  return g;
}

// Every box the controller assembles (through the planner's queue) equals, bit for bit, the box
// section 5's plan gives for the same slice; so do region_centre and initial_zmp.
template <typename T, int N>
void check_queue_reproduces_plan(const cmpc::GaitParams<T>& g, T horizon, const std::string& what) {
  cmpc::AxisControllerParams<T> p = cmpc_test::paper_params_x<T>();
  p.horizon_time = horizon;
  for (Axis axis : {Axis::X, Axis::Y}) {
    cmpc::ContingencyMpc<T, N, 1> c1;
    CHECK_TEXT(c1.configure(p, g, axis) == cmpc::Status::Ok, what.c_str());
    const cmpc::ZmpRegionPlan<T>& plan = c1.plan();
    const T dt = c1.dt();
    const int ticks = static_cast<int>(plan.walk_duration() / dt) + 2 * N;
    CHECK_TEXT(same_bits(plan.region(T(0), axis).centre(), c1.initial_zmp()), what.c_str());
    cmpc::CondensedQp<T, N> qp;
    cmpc::TickTerms<T> terms;
    for (int k = 0; k < ticks; k += (k % 7 == 3 ? 1 : 2)) {
      CHECK_TEXT(c1.assemble(k, cmpc::AxisMeasurement<T>{}, T(0), qp, terms) == cmpc::Status::Ok, what.c_str());
      for (int i = 0; i < N; ++i) {
        const cmpc::Interval<T> want = plan.region(T(k + i) * dt, axis);
        if (!same_bits(want.lo, qp.lb(i)) || !same_bits(want.hi, qp.ub(i))) {
          const std::string msg = what + " axis " + std::to_string(int(axis)) + " k " + std::to_string(k) +
                                  " i " + std::to_string(i) + ": plan [" + std::to_string(double(want.lo)) +
                                  ", " + std::to_string(double(want.hi)) + "] queue [" +
                                  std::to_string(double(qp.lb(i))) + ", " + std::to_string(double(qp.ub(i))) + "]";
          FAIL(msg.c_str());
        }
      }
      CHECK_TEXT(same_bits(plan.region(T(k) * dt, axis).centre(), c1.region_centre(k)), what.c_str());
    }
  }
}

FootBox<double> foot_at(double x, double y) { return FootBox<double>{x, y, 0.01, 0.01}; }

// Standing at the origin, feet at y = +-0.05; steps of 0.1 s single + 0.05 s double stance.
Queue standing_queue() {
  Queue q;
  CHECK(q.place_feet(foot_at(0.0, 0.05), foot_at(0.0, -0.05)) == cmpc::Status::Ok);
  return q;
}

Footstep<double> step(int index, Foot foot, double x, double y, double t_ss = 0.1, double t_ds = 0.05) {
  Footstep<double> s;
  s.index = index;
  s.foot = foot;
  s.box = foot_at(x, y);
  s.t_ss = t_ss;
  s.t_ds = t_ds;
  return s;
}

// A complete plan of `count` alternating steps from index r (right foot first when r is even),
// striding 0.05 m from x0.
Plan walk_plan(int r, int count, double start, double x0 = 0.0) {
  Plan p;
  p.plan_id = 7;
  p.first_index = r;
  p.start_time = start;
  p.count = count;
  p.complete = true;
  for (int i = 0; i < count; ++i) {
    const bool right = (r + i) % 2 == 0;
    p.steps[i] = step(r + i, right ? Foot::Right : Foot::Left, x0 + 0.05 * (i + 1), right ? -0.05 : 0.05);
  }
  return p;
}

void check_interval(double lo, double hi, const cmpc::Interval<double>& got, double tol = 1e-15) {
  DOUBLES_EQUAL(lo, got.lo, tol);
  DOUBLES_EQUAL(hi, got.hi, tol);
}

}  // namespace

TEST_GROUP(FootstepQueueReproducesPlan){};

TEST(FootstepQueueReproducesPlan, PaperGaitAllVariantsBitForBit) {
  for (auto init : {cmpc::InitRegion::Hull, cmpc::InitRegion::Moving})
    for (auto end : {cmpc::PlanEnd::Continue, cmpc::PlanEnd::Stop})
      for (auto first : {Foot::Right, Foot::Left}) {
        cmpc::GaitParams<double> g;
        g.init_region = init;
        g.plan_end = end;
        g.first = first;
        check_queue_reproduces_plan<double, 100>(g, 1.0, "paper double");
        cmpc::GaitParams<float> gf;
        gf.init_region = init;
        gf.plan_end = end;
        gf.first = first;
        check_queue_reproduces_plan<float, 100>(gf, 1.0f, "paper float");
        check_queue_reproduces_plan<double, 20>(g, 1.0, "paper N 20");
        check_queue_reproduces_plan<double, 200>(g, 1.0, "paper N 200");
      }
}

TEST(FootstepQueueReproducesPlan, RandomGaitsBitForBit) {
  cmpc_test::Random r(18);
  for (int trial = 0; trial < 60; ++trial) {
    const double horizon = r.uniform(0.3, 1.5);
    const cmpc::GaitParams<double> g = random_gait(r);
    const std::string what = "random gait " + std::to_string(trial);
    if (trial % 2 == 0) check_queue_reproduces_plan<double, 50>(g, horizon, what);
    else check_queue_reproduces_plan<double, 20>(g, horizon, what);
  }
}

// The controllers slide a 4-step window of the queue over the horizon, so a horizon that sees
// more steps than a whole queue holds still gets the plan's boxes, bit for bit: 0.05 s steps
// under a 1.5 s horizon (30 steps), and 0.012 s steps, several per 0.05 s slice (N = 20, T_c = 1).
// The whole-horizon queue (planned_queue) says it cannot hold them.
TEST(FootstepQueueReproducesPlan, ShortStepsAndLongHorizonsThroughTheWindow) {
  cmpc::GaitParams<double> g;
  g.T_ss = 0.05;
  g.T_ds = 0.0;
  check_queue_reproduces_plan<double, 100>(g, 1.5, "0.05 s steps, T_c 1.5 s");
  g.plan_end = cmpc::PlanEnd::Stop;
  check_queue_reproduces_plan<double, 100>(g, 1.5, "0.05 s steps, stop");
  cmpc::GaitParams<double> fast;
  fast.T_ss = 0.008;
  fast.T_ds = 0.004;
  check_queue_reproduces_plan<double, 20>(fast, 1.0, "0.012 s steps, N 20");
  g.plan_end = cmpc::PlanEnd::Continue;
  cmpc::ContingencyMpc<double, 100, 1> c1;
  CHECK(c1.configure(cmpc_test::paper_params_x<double>(), g, Axis::X) == cmpc::Status::Ok);
  Queue whole;
  CHECK_FALSE(c1.planned_queue(30, whole));  // 20 steps in a 1 s horizon: more than 16
  CHECK(c1.configure(cmpc_test::paper_params_x<double>(), cmpc::GaitParams<double>{}, Axis::X) == cmpc::Status::Ok);
  CHECK(c1.planned_queue(0, whole));  // the paper's: 7 steps
}

TEST_GROUP(FootstepQueueRules){};

TEST(FootstepQueueRules, RegionsOfAnAcceptedPlanAndStandingAfterIt) {
  Queue q = standing_queue();
  // Nothing queued: standing on both feet.
  check_interval(-0.06, 0.06, q.region(0.0, Axis::Y));
  check_interval(-0.01, 0.01, q.region(5.0, Axis::X));
  const Plan p = walk_plan(0, 2, 0.2);
  CHECK(q.replan(p, 0.1) == PlanStatus::Accepted);
  LONGS_EQUAL(2, q.count());
  // Before step 0 (t < 0.2): still the hull of both feet.
  check_interval(-0.06, 0.06, q.region(0.15, Axis::Y));
  // Step 0 swings the right foot: single stance on the left foot (0, +0.05).
  check_interval(0.04, 0.06, q.region(0.25, Axis::Y));
  check_interval(-0.01, 0.01, q.region(0.25, Axis::X));
  // Its double stance, halfway (t = 0.325): the box midway to the right foot at (0.05, -0.05).
  check_interval(-0.01, 0.01, q.region(0.325, Axis::Y), 1e-12);
  check_interval(0.015, 0.035, q.region(0.325, Axis::X), 1e-12);
  // Step 1 swings the left foot: single stance on the right foot where it landed.
  check_interval(-0.06, -0.04, q.region(0.40, Axis::Y));
  check_interval(0.04, 0.06, q.region(0.40, Axis::X));
  // Past the end (t >= 0.5): standing on the last two feet, (0.05, -0.05) and (0.10, 0.05). They
  // are staggered (no overlap along either axis): the box inside them is the landed foot's (the
  // bounding box, section 5's hull, would hold (0.04, 0.06), off both feet).
  check_interval(0.04, 0.06, q.region(0.5 + 1e-9, Axis::Y));
  check_interval(0.09, 0.11, q.region(0.5 + 1e-9, Axis::X));
  check_interval(0.09, 0.11, q.region(100.0, Axis::X));
  q.set_standing_bounding_box(true);
  check_interval(-0.06, 0.06, q.region(0.5 + 1e-9, Axis::Y));
  check_interval(0.04, 0.11, q.region(0.5 + 1e-9, Axis::X));
  q.set_standing_bounding_box(false);
  // advance() lands the feet; the region past the end is unchanged.
  q.advance(0.6);
  LONGS_EQUAL(0, q.count());
  LONGS_EQUAL(2, q.head_index());
  DOUBLES_EQUAL(0.10, q.foot(Foot::Left).x, 1e-15);
  DOUBLES_EQUAL(0.05, q.foot(Foot::Right).x, 1e-15);
  check_interval(0.09, 0.11, q.region(0.6, Axis::X));
  // A closing step brings the right foot beside the left: standing spans both feet along y.
  CHECK(q.replan(walk_plan(2, 1, 0.7, 0.05), 0.6) == PlanStatus::Accepted);
  check_interval(0.09, 0.11, q.region(1.0, Axis::X));
  check_interval(-0.06, 0.06, q.region(1.0, Axis::Y));
}

TEST(FootstepQueueRules, ReplaceFromAnIndexKeepsEarlierStepsAndDropsLaterOnes) {
  Queue q = standing_queue();
  CHECK(q.replan(walk_plan(0, 6, 0.2), 0.0) == PlanStatus::Accepted);
  // At t = 0.25 step 0 is in single stance; replace from step 2 (starts at 0.5) with a side-step
  // of the right foot to y = -0.15 and a stop.
  Plan side;
  side.first_index = 2;
  side.start_time = 0.5;
  side.count = 1;
  side.complete = true;
  side.steps[0] = step(2, Foot::Right, 0.10, -0.15);
  CHECK(q.replan(side, 0.25) == PlanStatus::Accepted);
  LONGS_EQUAL(3, q.count());
  DOUBLES_EQUAL(0.5, q.start_of(2), 1e-15);
  DOUBLES_EQUAL(-0.15, q.step(2).box.y, 1e-15);
  // Steps 0 and 1 unchanged.
  DOUBLES_EQUAL(-0.05, q.step(0).box.y, 1e-15);
  DOUBLES_EQUAL(0.10, q.step(1).box.x, 1e-15);
  // After the side-step: standing on (0.10, +0.05) and (0.10, -0.15).
  check_interval(-0.16, 0.06, q.region(1.0, Axis::Y));
  // Appending at one past the last (index 3) continues the timing; a stop plan (no steps) from 3
  // changes nothing, a stop plan from 2 drops the side-step.
  Plan stop;
  stop.first_index = 2;
  stop.count = 0;
  stop.complete = true;
  CHECK(q.replan(stop, 0.3) == PlanStatus::Accepted);
  LONGS_EQUAL(2, q.count());
  CHECK(q.replan(walk_plan(2, 2, 0.5, 0.10), 0.3) == PlanStatus::Accepted);
  LONGS_EQUAL(4, q.count());
  CHECK(q.replan(walk_plan(4, 1, 0.8, 0.20), 0.3) == PlanStatus::Accepted);
  LONGS_EQUAL(5, q.count());
}

TEST(FootstepQueueRules, AStepThatHasStartedCannotChange) {
  Queue q = standing_queue();
  CHECK(q.replan(walk_plan(0, 4, 0.2), 0.0) == PlanStatus::Accepted);
  // Step 1's single stance starts at 0.35: at 0.36 replacing from 1 is refused, from 2 accepted.
  CHECK(q.replan(walk_plan(1, 2, 0.35), 0.36) == PlanStatus::InSingleStance);
  // Also in its double stance (the foot has landed), and for step 0 long since begun.
  CHECK(q.replan(walk_plan(1, 2, 0.35), 0.47) == PlanStatus::InSingleStance);
  CHECK(q.replan(walk_plan(0, 2, 0.2), 0.21) == PlanStatus::InSingleStance);
  // The queue is untouched by the refusals.
  LONGS_EQUAL(4, q.count());
  DOUBLES_EQUAL(0.65, q.start_of(3), 1e-12);
  CHECK(q.replan(walk_plan(2, 2, 0.5, 0.10), 0.36) == PlanStatus::Accepted);
}

TEST(FootstepQueueRules, ALatePlanIsRefused) {
  Queue q = standing_queue();
  CHECK(q.replan(walk_plan(0, 2, 0.2), 0.3) == PlanStatus::Late);
  LONGS_EQUAL(0, q.count());
  CHECK(q.replan(walk_plan(0, 2, 0.3), 0.3) == PlanStatus::Accepted);
}

TEST(FootstepQueueRules, IncompleteOrInconsistentPlansAreRefusedWhole) {
  Queue q = standing_queue();
  CHECK(q.replan(walk_plan(0, 4, 0.2), 0.0) == PlanStatus::Accepted);
  const auto refused = [&](Plan p, const char* what) {
    CHECK_TEXT(q.replan(p, 0.25) == PlanStatus::Inconsistent, what);
    LONGS_EQUAL_TEXT(4, q.count(), what);
  };
  Plan p = walk_plan(2, 2, 0.5, 0.10);
  p.complete = false;
  refused(p, "no end-of-plan marker");
  p = walk_plan(2, 2, 0.5, 0.10);
  p.steps[1].index = 4;
  refused(p, "index gap");
  p = walk_plan(6, 1, 0.8);
  refused(p, "starts after a gap in the queue");
  p = walk_plan(2, 2, 0.5, 0.10);
  p.steps[0].t_ss = 0.0;
  refused(p, "T_ss = 0");
  p = walk_plan(2, 2, 0.5, 0.10);
  p.steps[1].t_ds = -0.01;
  refused(p, "T_ds < 0");
  p = walk_plan(2, 2, 0.5, 0.10);
  p.steps[0].box.hy = 0.0;
  refused(p, "zero half size");
  p = walk_plan(2, 2, 0.5, 0.10);
  p.steps[0].box.x = std::nan("");
  refused(p, "NaN position");
  p = walk_plan(2, 2, 0.5 + 2e-6, 0.10);
  refused(p, "start not at the end of the previous step");
  p = walk_plan(2, 2, 0.5, 0.10);
  p.count = -1;
  refused(p, "negative count");
  // Before the queue's first index: step -1 never existed.
  Queue fresh = standing_queue();
  fresh.set_next_index(5);
  CHECK(fresh.replan(walk_plan(4, 1, 0.2), 0.0) == PlanStatus::Inconsistent);
  CHECK(fresh.replan(walk_plan(5, 1, 0.2), 0.0) == PlanStatus::Accepted);
}

TEST(FootstepQueueRules, APlanThatDoesNotFitIsRefused) {
  Queue q = standing_queue();
  CHECK(q.replan(walk_plan(0, 10, 0.2), 0.0) == PlanStatus::Accepted);
  cmpc::FootstepPlan<double, 32> big;
  big.first_index = 10;
  big.start_time = q.end_of(9);
  big.count = 7;  // 10 + 7 > 16
  big.complete = true;
  for (int i = 0; i < big.count; ++i) big.steps[i] = step(10 + i, i % 2 ? Foot::Left : Foot::Right, 0.0, 0.0);
  CHECK(q.replan(big, 0.0) == PlanStatus::Full);
  big.count = 6;
  CHECK(q.replan(big, 0.0) == PlanStatus::Accepted);
  LONGS_EQUAL(16, q.count());
}

TEST(FootstepQueueRules, ATurnedFootEntersAsTheBoxThatFitsInsideIt) {
  // A 0.16 x 0.09 sole: unturned, the box itself.
  const FootBox<double> b0 = cmpc::turned_foot_box(0.1, 0.2, 0.08, 0.045, 0.0);
  DOUBLES_EQUAL(0.08, b0.hx, 0.0);
  DOUBLES_EQUAL(0.045, b0.hy, 0.0);
  DOUBLES_EQUAL(0.1, b0.x, 0.0);
  // Turned by 30 degrees: every corner of the box lies inside the turned sole (to 1e-15 m), and a
  // corner touches its edge (the largest box of its proportions).
  for (double yaw : {0.3, 0.5235987755982988, -1.0, 1.5707963267948966, 2.5}) {
    const FootBox<double> b = cmpc::turned_foot_box(0.0, 0.0, 0.08, 0.045, yaw);
    CHECK(b.hx > 0.0 && b.hy > 0.0);
    DOUBLES_EQUAL(0.08 / 0.045, b.hx / b.hy, 1e-12);
    double worst = -1.0;
    for (double sx : {-1.0, 1.0})
      for (double sy : {-1.0, 1.0}) {
        // The corner in the sole's own frame.
        const double u = std::cos(yaw) * sx * b.hx + std::sin(yaw) * sy * b.hy;
        const double v = -std::sin(yaw) * sx * b.hx + std::cos(yaw) * sy * b.hy;
        const double slack = std::fmin(0.08 - std::fabs(u), 0.045 - std::fabs(v));
        CHECK(slack >= -1e-15);
        worst = std::fmax(worst, -slack);
      }
    DOUBLES_EQUAL(0.0, worst, 1e-15);
  }
}

// Random plans, re-plans at random times and advances: whatever is accepted or refused, every
// region lies inside the convex hull of the feet in contact at that time, computed here from the
// queue's own steps (the stance foot in single stance, both feet otherwise).
namespace {

struct Pt {
  double x, y;
};

// Is the point inside the convex hull of the boxes' corners? (Andrew's monotone chain.)
bool in_hull(const FootBox<double>* boxes, int nb, Pt p) {
  Pt pts[8];
  int n = 0;
  for (int b = 0; b < nb; ++b)
    for (double sx : {-1.0, 1.0})
      for (double sy : {-1.0, 1.0}) pts[n++] = Pt{boxes[b].x + sx * boxes[b].hx, boxes[b].y + sy * boxes[b].hy};
  for (int i = 1; i < n; ++i)
    for (int j = i; j > 0 && (pts[j].x < pts[j - 1].x || (pts[j].x == pts[j - 1].x && pts[j].y < pts[j - 1].y)); --j) {
      const Pt t = pts[j];
      pts[j] = pts[j - 1];
      pts[j - 1] = t;
    }
  const auto cross = [](Pt o, Pt a, Pt b) { return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x); };
  Pt h[16];
  int k = 0;
  for (int i = 0; i < n; ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], pts[i]) <= 0) --k;
    h[k++] = pts[i];
  }
  for (int i = n - 2, t = k + 1; i >= 0; --i) {
    while (k >= t && cross(h[k - 2], h[k - 1], pts[i]) <= 0) --k;
    h[k++] = pts[i];
  }
  for (int i = 0; i + 1 < k; ++i) {
    const double ex = h[i + 1].x - h[i].x, ey = h[i + 1].y - h[i].y;
    const double len = std::sqrt(ex * ex + ey * ey);
    if (cross(h[i], h[i + 1], p) < -1e-12 * len) return false;
  }
  return true;
}

Plan random_plan(cmpc_test::Random& r, const Queue& q, double now) {
  Plan p;
  p.plan_id = static_cast<std::uint32_t>(r.next());
  // Mostly from a valid index at a valid time; sometimes anything.
  const int span = q.count();
  p.first_index = q.head_index() + r.integer(r.chance(0.1) ? -2 : 0, span + (r.chance(0.1) ? 2 : 0));
  const int keep = p.first_index - q.head_index();
  double start = now + r.uniform(0.0, 0.3);
  if (keep > 0 && keep <= span && r.chance(0.8)) start = q.end_of(keep - 1);
  if (r.chance(0.1)) start = now - r.uniform(0.0, 0.2);
  p.start_time = start;
  p.count = r.integer(0, r.chance(0.1) ? 20 : 8);
  if (p.count > 16) p.count = 16;
  p.complete = !r.chance(0.05);
  Foot foot = r.chance(0.5) ? Foot::Left : Foot::Right;
  double x = 0.0, y = 0.0;
  for (int i = 0; i < p.count; ++i) {
    x += r.uniform(-0.1, 0.2);
    y = (foot == Foot::Left ? 0.05 : -0.05) + r.uniform(-0.05, 0.05);
    const double yaw = r.uniform(-0.8, 0.8);
    p.steps[i].index = p.first_index + i;
    p.steps[i].foot = foot;
    p.steps[i].box = cmpc::turned_foot_box(x, y, r.uniform(0.005, 0.05), r.uniform(0.005, 0.05), yaw);
    p.steps[i].t_ss = r.chance(0.03) ? 0.0 : r.uniform(0.02, 0.3);
    p.steps[i].t_ds = r.chance(0.2) ? 0.0 : r.uniform(0.0, 0.1);
    if (!r.chance(0.1)) foot = foot == Foot::Left ? Foot::Right : Foot::Left;  // sometimes the same foot again
  }
  return p;
}

bool same_box(const FootBox<double>& a, const FootBox<double>& b) {
  return same_bits(a.x, b.x) && same_bits(a.y, b.y) && same_bits(a.hx, b.hx) && same_bits(a.hy, b.hy);
}

bool same_queue(const Queue& a, const Queue& b) {
  if (a.count() != b.count() || a.head_index() != b.head_index()) return false;
  if (!same_box(a.foot(Foot::Left), b.foot(Foot::Left)) || !same_box(a.foot(Foot::Right), b.foot(Foot::Right)))
    return false;
  for (int j = 0; j < a.count(); ++j) {
    const Footstep<double>&sa = a.step(j), &sb = b.step(j);
    if (sa.index != sb.index || sa.foot != sb.foot || !same_box(sa.box, sb.box) || !same_bits(sa.t_ss, sb.t_ss) ||
        !same_bits(sa.t_ds, sb.t_ds) || !same_bits(a.start_of(j), b.start_of(j)))
      return false;
  }
  return true;
}

// The feet in contact at t from the queue's steps, independently of its region code.
int contact_feet(const Queue& q, double t, FootBox<double> out[2]) {
  FootBox<double> feet[2] = {q.foot(Foot::Left), q.foot(Foot::Right)};
  for (int j = 0; j < q.count(); ++j) {
    const Footstep<double>& s = q.step(j);
    const int swing = s.foot == Foot::Left ? 0 : 1;
    if (t < q.start_of(j) - 1e-9) break;
    if (t < q.start_of(j) + s.t_ss - 1e-9) {
      out[0] = feet[1 - swing];  // single stance: the other foot only
      return 1;
    }
    feet[swing] = s.box;  // landed (double stance or later)
    if (t < q.end_of(j) - 1e-9) {
      out[0] = feet[0];
      out[1] = feet[1];
      return 2;  // double stance: the hull of the stance foot and the landed one
    }
  }
  out[0] = feet[0];
  out[1] = feet[1];
  return 2;
}

}  // namespace

TEST(FootstepQueueRules, RandomReplansNeverGiveARegionTheFeetDoNotCover) {
  cmpc_test::Random r(1818);
  int accepted = 0, refused[6] = {0, 0, 0, 0, 0, 0};
  for (int run = 0; run < 200; ++run) {
    Queue q = standing_queue();
    double now = 0.0;
    for (int event = 0; event < 40; ++event) {
      now += r.uniform(0.0, 0.15);
      if (r.chance(0.5)) q.advance(now);
      const Plan p = random_plan(r, q, now);
      const Queue before = q;
      const PlanStatus st = q.replan(p, now);
      if (st == PlanStatus::Accepted) {
        ++accepted;
        LONGS_EQUAL(p.first_index - before.head_index() + p.count, q.count());
      } else {
        ++refused[static_cast<int>(st)];
        CHECK(same_queue(before, q));  // refused whole: untouched
      }
      CHECK(q.count() >= 0 && q.count() <= Queue::kCapacity);
      // Regions over the next 1.5 s, swept in time order with a hint, then one by one.
      int hint = 0;
      for (int i = 0; i < 60; ++i) {
        const double t = now + 0.025 * i;
        const cmpc::Interval<double> rx = q.region(t, Axis::X, hint);
        int hint_y = 0;
        const cmpc::Interval<double> ry = q.region(t, Axis::Y, hint_y);
        const cmpc::Interval<double> rx1 = q.region(t, Axis::X);
        CHECK(same_bits(rx.lo, rx1.lo) && same_bits(rx.hi, rx1.hi));
        CHECK(rx.lo <= rx.hi && ry.lo <= ry.hi);
        FootBox<double> feet[2];
        const int nf = contact_feet(q, t, feet);
        for (double cx : {rx.lo, rx.hi})
          for (double cy : {ry.lo, ry.hi}) {
            if (!in_hull(feet, nf, Pt{cx, cy})) {
              std::string msg = "run " + std::to_string(run) + " event " + std::to_string(event) +
                                      " t " + std::to_string(t) + ": corner " + std::to_string(cx) + "," +
                                      std::to_string(cy) + " outside the feet";
              for (int f = 0; f < nf; ++f)
                msg += " [" + std::to_string(feet[f].x) + "," + std::to_string(feet[f].y) + " h " +
                       std::to_string(feet[f].hx) + "," + std::to_string(feet[f].hy) + "]";
              msg += " count " + std::to_string(q.count()) + " now " + std::to_string(now);
              for (int j = 0; j < q.count(); ++j)
                msg += " {" + std::to_string(q.step(j).foot == Foot::Left) + " " + std::to_string(q.start_of(j)) +
                       ".." + std::to_string(q.end_of(j)) + " ss " + std::to_string(q.step(j).t_ss) + "}";
              FAIL(msg.c_str());
            }
          }
      }
    }
  }
  // The draw reaches acceptance and every refusal the queue decides.
  CHECK(accepted > 100);
  for (PlanStatus s : {PlanStatus::InSingleStance, PlanStatus::Late, PlanStatus::Inconsistent, PlanStatus::Full})
    CHECK_TEXT(refused[static_cast<int>(s)] > 10, cmpc::to_string(s));
}

TEST_GROUP(FootstepQueueController){};

// The paper's C1 (N = 100, y axis) walks the straight plan through tick 40, then the planner's
// queue of tick 41 gets a re-plan: from the step after the next on, 0.01 m wider. The tick
// after the re-plan warm-starts from the previous tick's active set and ends Optimal with the
// solution of a cold solve of the same QP (1e-9 m); the iterations it costs are printed.
TEST(FootstepQueueController, WarmStartSurvivesAReplan) {
  cmpc::ContingencyAxisController<double, 100, 1> c;
  cmpc::AxisControllerParams<double> p = cmpc_test::paper_params_x<double>();
  p.bounds.a_min = -0.22;
  p.bounds.a_max = 0.22;
  p.bounds.j_min = -2.0;
  p.bounds.j_max = 2.0;
  CHECK(c.configure(p, cmpc::GaitParams<double>{}, Axis::Y) == cmpc::Status::Ok);
  cmpc::AxisMeasurement<double> m;
  cmpc::AxisTickOutput<double> out;
  const int k_replan = 41;  // t = 0.41 s: step 2's single stance (0.40 .. 0.50)
  for (int k = 0; k < k_replan; ++k) {
    CHECK(c.tick(k, m, out) == cmpc::Status::Ok);
    // A still surface and the COM on the applied ZMP's side: a crude plant is enough here.
    m.com = m.com + 0.01 * m.com_vel;
    m.com_vel = m.com_vel + 0.01 * 37.73 * (m.com - out.zmp);
  }
  Queue q;
  CHECK(c.formulation().planned_queue(k_replan, q));
  const int slot = q.active_slot(0.41);
  CHECK(slot >= 0);
  const int r = q.step(slot).index + 2;  // the step after the next: room to widen the walk
  Plan side;
  side.first_index = r;
  side.start_time = q.end_of(slot + 1);
  side.count = 6;
  side.complete = true;
  for (int i = 0; i < side.count; ++i) {
    Footstep<double> s = q.step(slot + 2 + i);
    s.box.y += s.box.y > 0 ? 0.01 : -0.01;
    side.steps[i] = s;
  }
  CHECK(q.replan(side, 0.41) == PlanStatus::Accepted);
  int warm_iterations = 0;
  for (int k = k_replan; k < k_replan + 30; ++k) {
    q.advance(k * 0.01);
    CHECK(c.tick(k, q, m, out) == cmpc::Status::Ok);
    CHECK(out.outcome == cmpc::TickOutcome::HardSolved);
    if (k == k_replan) {
      warm_iterations = out.solve.iterations;
      cmpc::DualActiveSetSolver<double, 100> cold;
      const cmpc::SolveResult<double> rc = cold.solve(c.last_qp(), cmpc::WarmStart::Cold);
      CHECK(rc.status == cmpc::SolveStatus::Optimal);
      DOUBLES_EQUAL(cold.zmp_command(), out.zmp, 1e-9);
      UT_PRINT(("re-plan tick: warm-started " + std::to_string(warm_iterations) + " active-set changes, cold " +
                std::to_string(rc.iterations)).c_str());
      // The boxes are the new plan's: the wider feet at y = +-0.06 (half size 0.01).
      DOUBLES_EQUAL(0.07, c.last_qp().ub.maxCoeff(), 1e-12);
      DOUBLES_EQUAL(-0.07, c.last_qp().lb.minCoeff(), 1e-12);
    }
    m.com = m.com + 0.01 * m.com_vel;
    m.com_vel = m.com_vel + 0.01 * 37.73 * (m.com - out.zmp);
  }
}

// The closed-form check of a re-plan: at t = 0.41 s (the walk of WarmStartSurvivesAReplan) walking
// 0.10 m wider from the very next step cannot be balanced from the measured state (the y axis's
// hard QP is infeasible): refused Infeasible, the queue keeps the straight walk; 0.01 m wider from
// the step after the next is accepted.
TEST(FootstepQueueController, AnInfeasibleReplanKeepsThePreviousPlan) {
  using C1 = cmpc::ContingencyMpc<double, 100, 1>;
  C1 fx, fy;
  cmpc::AxisControllerParams<double> p = cmpc_test::paper_params_x<double>();
  CHECK(fx.configure(p, cmpc::GaitParams<double>{}, Axis::X) == cmpc::Status::Ok);
  p.bounds.a_min = -0.22;
  p.bounds.a_max = 0.22;
  p.bounds.j_min = -2.0;
  p.bounds.j_max = 2.0;
  CHECK(fy.configure(p, cmpc::GaitParams<double>{}, Axis::Y) == cmpc::Status::Ok);
  // Walk both axes to tick 41 as above.
  cmpc::ContingencyAxisController<double, 100, 1> cx, cy;
  CHECK(cx.configure(cmpc_test::paper_params_x<double>(), cmpc::GaitParams<double>{}, Axis::X) == cmpc::Status::Ok);
  CHECK(cy.configure(p, cmpc::GaitParams<double>{}, Axis::Y) == cmpc::Status::Ok);
  cmpc::AxisMeasurement<double> mx, m;
  cmpc::AxisTickOutput<double> out;
  const int k = 41;
  for (int i = 0; i < k; ++i) {
    CHECK(cx.tick(i, mx, out) == cmpc::Status::Ok);
    mx.com = mx.com + 0.01 * mx.com_vel;
    mx.com_vel = mx.com_vel + 0.01 * 37.73 * (mx.com - out.zmp);
    CHECK(cy.tick(i, m, out) == cmpc::Status::Ok);
    m.com = m.com + 0.01 * m.com_vel;
    m.com_vel = m.com_vel + 0.01 * 37.73 * (m.com - out.zmp);
  }
  Queue q;
  CHECK(fy.planned_queue(k, q));
  const int slot = q.active_slot(0.41);
  const auto wider = [&](int skip, double by) {
    Plan w;
    w.first_index = q.step(slot).index + skip;
    w.start_time = q.end_of(slot + skip - 1);
    w.count = 5;
    w.complete = true;
    for (int i = 0; i < w.count; ++i) {
      Footstep<double> s = q.step(slot + skip + i);
      s.box.y += s.box.y > 0 ? by : -by;
      w.steps[i] = s;
    }
    return w;
  };
  cmpc::ReplanAxis<C1, double> axes[2];
  axes[0].formulation = &fx;
  axes[0].measurement = mx;
  axes[0].z_prev = cx.previous_zmp();
  axes[1].formulation = &fy;
  axes[1].measurement = m;
  axes[1].z_prev = cy.previous_zmp();
  static cmpc::CondensedQp<double, 100> scratch;
  const Queue before = q;
  const PlanStatus wide = cmpc::replan_checked(q, wider(1, 0.10), 0.41, k, axes, scratch);
  STRCMP_EQUAL("infeasible", cmpc::to_string(wide));
  CHECK(same_queue(before, q));
  CHECK(cmpc::replan_checked(q, wider(2, 0.01), 0.41, k, axes, scratch) == PlanStatus::Accepted);
  DOUBLES_EQUAL(before.step(slot + 2).box.y + (before.step(slot + 2).box.y > 0 ? 0.01 : -0.01), q.step(slot + 2).box.y,
                1e-15);
}
