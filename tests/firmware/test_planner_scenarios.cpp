// The planner node's scenarios end to end (issue 18): cmpc-sil's lock-step run with the gait from
// the planner (gait.source = planner), the firmware loop unchanged, C1 on the paper's setup.
// Each scenario, with the surface at rest (scenario.kind = none; the controller keeps the paper's
// sine bounds, x +-0.04, y +-0.22 m/s^2) and some with the paper's sine too:
// - the ZMP the loop commands stays inside the region of the plan that was active at that tick
//   (loop.queue().region at the tick's plan time), to kRegionTol, at every tick of a walking state;
// - no safe stop, and every plan gets its answer: accepted, or the refusal scenario's reason
//   (late, in_single_stance, inconsistent for the partial plan, infeasible), the robot walking on
//   with its previous plan (its last feet are the previous plan's, never the refused plan's);
// - after the plan ends the robot stands on its last two feet with an empty queue and its COM
//   comes to rest (at rest: |v| <= kRestSpeed at the run's end; with the sine: |v| <= kSineSpeed).
// - a planner that goes silent mid-walk: the robot walks the steps it has queued (Finishing) and
//   stands, never further (ignored for now: the firmware's slew limit on Running -> Finishing,
//   see the test).
// Cost: 15 runs of 2.5 to 6 s of robot time, 0.2 s in all in host-release, 1.7 s in host-debug.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "fw_test_support.hpp"

#include <CppUTest/TestHarness.h>
// After TestHarness.h, which it needs.
#include <CppUTest/MemoryLeakWarningPlugin.h>

namespace fw = cmpc::fw;
using cmpc::proto::LoopState;
using cmpc::sil::PlanTick;
using cmpc::sil::SilResult;
using cmpc::tools::PlanKind;
using cmpc::tools::SentPlan;

namespace {

// The commanded ZMP and the region are both doubles the loop computed; the solver meets its
// boxes to feasibility_tol (1e-11 m) and the slew limit never leaves them: 1e-9 m is 1000 times
// that, far below the 0.1 mm the plans carry.
constexpr double kRegionTol = 1e-9;   // m
constexpr double kFootHalf = 0.01;   // m: the paper's feet, d_x / 2 = d_y / 2 (a turned foot's box is smaller)
constexpr double kRestSpeed = 3e-3;   // m/s at the run's end, surface at rest (measured <= 1.1e-3),
                                      // and still slowing (check_slowing)
constexpr double kSineSpeed = 5e-2;   // m/s at the run's end, the paper's sine (measured <= 1.1e-2)

const std::vector<std::string> kAtRest = {"scenario.kind=none", "x.a_min=-0.04", "x.a_max=0.04", "y.a_min=-0.22",
                                          "y.a_max=0.22"};

SilResult run_scenario(const std::string& scenario, std::vector<std::string> sets) {
  sets.push_back("controller.kind=c1");
  sets.push_back("planner.scenario=" + scenario);
  const cmpc::sil::HostConfig hc = cmpc_fw_test::paper(sets);
  return cmpc::sil::run_sil(hc, cmpc::sim::ControllerKind::Contingency, cmpc_fw_test::quiet());
}

bool walking(LoopState s) { return s == LoopState::Running || s == LoopState::Standing || s == LoopState::Finishing; }

// The ZMP inside the active region at every tick of a walking state; returns the ticks compared.
std::size_t check_regions(const SilResult& r, const std::string& what) {
  std::size_t n = 0, ran = 0, slewed = 0;
  double worst = 0.0, differ = 0.0;
  std::int64_t worst_k = -1;
  for (const PlanTick& t : r.plan_ticks) {
    if (!walking(t.state)) continue;
    ++n;
    const fw::TickReport& rep = r.reports[static_cast<std::size_t>(t.k)];
    // A rate-limited tick (the change between the controller and Standing's balance law): the
    // target is the region's, the sent ZMP on its way there from the last one, so it is checked
    // against the feet down (their bounding box, both feet in contact), not the region's box.
    const bool slewing = (rep.flags & fw::kFaultSlewing) != 0;
    if (slewing) ++slewed;
    for (int a = 0; a < 2; ++a) {
      if (slewing) {
        CHECK_TEXT(t.stance == 'B', (what + ": slewing with a foot in the air").c_str());
        const double lo = std::fmin(t.left[a], t.right[a]) - kFootHalf, hi = std::fmax(t.left[a], t.right[a]) + kFootHalf;
        CHECK_TEXT(t.zmp[a] >= lo - kRegionTol && t.zmp[a] <= hi + kRegionTol, (what + ": slewing off the feet").c_str());
        CHECK_TEXT(rep.target[a] >= t.region_lo[a] - kRegionTol && rep.target[a] <= t.region_hi[a] + kRegionTol,
                   (what + ": a target outside the region").c_str());
        continue;
      }
      const double out = std::fmax(t.region_lo[a] - t.zmp[a], t.zmp[a] - t.region_hi[a]);
      if (out > worst) {
        worst = out;
        worst_k = t.k;
      }
      if (!t.ran[a]) continue;
      // The region recorded is the one the controller's QP had for slice 0 (its box).
      const cmpc::sim::TickRecord& q = r.runs[static_cast<std::size_t>(a)].ticks[static_cast<std::size_t>(t.k)];
      differ = std::fmax(differ, std::fmax(std::fabs(q.region_lo - t.region_lo[a]), std::fabs(q.region_hi - t.region_hi[a])));
      ++ran;
    }
  }
  std::printf("\n%s: %zu ticks (%zu rate-limited), ZMP outside the active region by %.3g m at most", what.c_str(), n,
              slewed, worst);
  if (worst_k >= 0) std::printf(" (tick %lld, %s)", static_cast<long long>(worst_k),
                                cmpc::proto::to_string(r.plan_ticks[static_cast<std::size_t>(worst_k)].state));
  CHECK_TEXT(ran > n, (what + ": the controllers ran (both axes) in most ticks").c_str());
  DOUBLES_EQUAL(0.0, differ, kRegionTol);
  CHECK_TEXT(worst <= kRegionTol, what.c_str());
  CHECK_TEXT(n * 10 >= r.plan_ticks.size() * 9, (what + ": walking states in at least 90% of the ticks").c_str());
  return n;
}

// No safe stop, and every plan answered as its kind must be.
void check_answers(const SilResult& r, const std::string& what) {
  LONGS_EQUAL_TEXT(0, static_cast<long>(r.loop.safe_stop_entries), what.c_str());
  LONGS_EQUAL_TEXT(0, static_cast<long>(r.state_ticks[static_cast<std::size_t>(LoopState::SafeStop)]), what.c_str());
  CHECK_TEXT(!r.plans.empty(), what.c_str());
  for (const SentPlan& p : r.plans) {
    const int want = cmpc::tools::expected_answer(p.kind);
    const int got = p.answer;
    const std::string line = what + ": plan " + std::to_string(p.plan_id) + " " + cmpc::tools::to_string(p.kind) +
                             " answered " + std::to_string(got);
    LONGS_EQUAL_TEXT(want < 0 ? 0 : want, got, line.c_str());
  }
}

// The steps the controller accepted, the last version of each index.
std::vector<cmpc::tools::ScriptStep> accepted_steps(const SilResult& r) {
  std::vector<cmpc::tools::ScriptStep> s;
  for (const SentPlan& p : r.plans) {
    if (p.answer != 0) continue;
    for (const cmpc::tools::ScriptStep& st : p.steps) {
      if (static_cast<std::size_t>(st.index) > s.size()) s.resize(static_cast<std::size_t>(st.index));
      s[static_cast<std::size_t>(st.index - 1)] = st;
    }
  }
  return s;
}

// At rest the COM is still slowing at tick k: its speed at most 0.8 of 0.3 s before (measured
// 0.24 to 0.54).
void check_slowing(const SilResult& r, std::int64_t k, const std::string& what) {
  const PlanTick& now = r.plan_ticks.at(static_cast<std::size_t>(k));
  const PlanTick& before = r.plan_ticks.at(static_cast<std::size_t>(k - 30));
  const double v = std::hypot(now.com_vel[0], now.com_vel[1]), u = std::hypot(before.com_vel[0], before.com_vel[1]);
  std::printf(" (%.3g m/s 0.3 s before)", u);
  CHECK_TEXT(v <= 0.8 * u, (what + ": the COM slows down").c_str());
}

// After the last accepted step's double stance: standing with an empty queue on its two last
// feet, the COM coming to rest.
void check_stands(const SilResult& r, const std::string& what, double max_speed) {
  const std::vector<cmpc::tools::ScriptStep> steps = accepted_steps(r);
  CHECK_TEXT(steps.size() >= 2, what.c_str());
  const cmpc::tools::ScriptStep& a = steps[steps.size() - 1];
  const cmpc::tools::ScriptStep& b = steps[steps.size() - 2];
  const double end = static_cast<double>(a.end_ms()) * 1e-3;
  const PlanTick& last = r.plan_ticks.back();
  CHECK_TEXT(last.plan_t > end + 0.5, (what + ": the run stands at least 0.5 s after the plan").c_str());
  for (const PlanTick& t : r.plan_ticks) {
    if (t.plan_t < end + 0.02) continue;
    CHECK_TEXT(t.state == LoopState::Standing, what.c_str());
    LONGS_EQUAL_TEXT(0, t.queued, what.c_str());
  }
  const double* feet[2] = {a.foot == cmpc::Foot::Left ? last.left : last.right, b.foot == cmpc::Foot::Left ? last.left : last.right};
  CHECK_TEXT(a.foot != b.foot, what.c_str());
  DOUBLES_EQUAL(a.x, feet[0][0], 0.5e-4);  // the wire's 0.1 mm
  DOUBLES_EQUAL(a.y, feet[0][1], 0.5e-4);
  DOUBLES_EQUAL(b.x, feet[1][0], 0.5e-4);
  DOUBLES_EQUAL(b.y, feet[1][1], 0.5e-4);
  const double v = std::hypot(last.com_vel[0], last.com_vel[1]);
  std::printf("; stands from %.2f s, COM speed at %.2f s %.3g m/s", end, last.plan_t, v);
  CHECK_TEXT(v <= max_speed, what.c_str());
  if (max_speed == kRestSpeed) check_slowing(r, last.k, what);
}

void walk_and_stop(const std::string& scenario, const std::vector<std::string>& sets, double max_speed,
                   const std::string& what) {
  const SilResult r = run_scenario(scenario, sets);
  check_regions(r, what);
  check_answers(r, what);
  check_stands(r, what, max_speed);
}

const SentPlan& only(const SilResult& r, PlanKind k) {
  const SentPlan* found = nullptr;
  int n = 0;
  for (const SentPlan& p : r.plans)
    if (p.kind == k) {
      found = &p;
      ++n;
    }
  LONGS_EQUAL(1, n);
  return *found;
}

// A refusal scenario: its plan refused with its reason, the walk going on with the previous plan
// (its steps are the ones walked: the refused plan's never became feet).
void refused(const std::string& scenario, PlanKind kind, const std::vector<std::string>& sets, double max_speed) {
  const std::string what = scenario + (sets == kAtRest ? " at rest" : " sine");
  const SilResult r = run_scenario(scenario, sets);
  check_regions(r, what);
  check_answers(r, what);
  check_stands(r, what, max_speed);
  const SentPlan& p = only(r, kind);
  LONGS_EQUAL(cmpc::tools::expected_answer(kind), p.answer);
  // The plan under way went on: no step of the refused plan was walked where it differs.
  const std::vector<cmpc::tools::ScriptStep> walked = accepted_steps(r);
  for (const cmpc::tools::ScriptStep& s : p.steps) {
    const cmpc::tools::ScriptStep& w = walked.at(static_cast<std::size_t>(s.index - 1));
    if (kind == PlanKind::Infeasible) CHECK(std::fabs(w.x - s.x) > 0.4);
    if (kind == PlanKind::Late) CHECK(w.start_ms != s.start_ms);
  }
  // Answered at the tick that took it (lock-step: the frames sent before tick k reach tick k).
  bool seen = false;
  for (const PlanTick& t : r.plan_ticks)
    if (t.k == p.tick_sent + (kind == PlanKind::Partial ? 1 : 0)) {
      LONGS_EQUAL(p.plan_id, t.status.plan_id);
      LONGS_EQUAL(p.answer, t.status.answer);
      seen = true;
    }
  CHECK(seen);
}

}  // namespace

TEST_GROUP(PlannerScenarios){
  // Host code (config loader statics) that CppUTest would report as leaks; LeakSanitizer checks.
  void setup() override { MemoryLeakWarningPlugin::saveAndDisableNewDeleteOverloads(); }
  void teardown() override { MemoryLeakWarningPlugin::restoreNewDeleteOverloads(); }
};

TEST(PlannerScenarios, TurnAtRest) { walk_and_stop("turn", kAtRest, kRestSpeed, "turn at rest"); }
TEST(PlannerScenarios, TurnSine) { walk_and_stop("turn", {}, kSineSpeed, "turn sine"); }
TEST(PlannerScenarios, SideStepAtRest) { walk_and_stop("side_step", kAtRest, kRestSpeed, "side_step at rest"); }
TEST(PlannerScenarios, InPlaceAtRest) { walk_and_stop("in_place", kAtRest, kRestSpeed, "in_place at rest"); }
TEST(PlannerScenarios, ReplanAtRest) {
  const SilResult r = run_scenario("replan", kAtRest);
  check_regions(r, "replan at rest");
  check_answers(r, "replan at rest");
  check_stands(r, "replan at rest", kRestSpeed);
  // The re-plan replaced the steps from the next-but-one on: its feet are the ones walked.
  const SentPlan& p = only(r, PlanKind::Replan);
  const std::vector<cmpc::tools::ScriptStep> walked = accepted_steps(r);
  for (const cmpc::tools::ScriptStep& s : p.steps) DOUBLES_EQUAL(s.x, walked.at(static_cast<std::size_t>(s.index - 1)).x, 0.0);
}
TEST(PlannerScenarios, ReplanSine) { walk_and_stop("replan", {}, kSineSpeed, "replan sine"); }

TEST(PlannerScenarios, LateIsRefused) { refused("late", PlanKind::Late, kAtRest, kRestSpeed); }
TEST(PlannerScenarios, PartialIsRefused) { refused("partial", PlanKind::Partial, kAtRest, kRestSpeed); }
TEST(PlannerScenarios, OverlapIsRefused) { refused("overlap", PlanKind::Overlap, kAtRest, kRestSpeed); }
TEST(PlannerScenarios, InfeasibleIsRefused) { refused("infeasible", PlanKind::Infeasible, kAtRest, kRestSpeed); }
TEST(PlannerScenarios, InfeasibleIsRefusedSine) { refused("infeasible", PlanKind::Infeasible, {}, kSineSpeed); }

// Walk, stand with an empty queue, walk again: the second walk is sent into the empty queue at
// ActiveStep, restart_lead (1 s) ahead of its start, after a pause of 2 s; then stand again.
TEST(PlannerScenarios, StartStopAtRest) {
  const SilResult r = run_scenario("start_stop", kAtRest);
  check_regions(r, "start_stop at rest");
  check_answers(r, "start_stop at rest");
  check_stands(r, "start_stop at rest", kRestSpeed);
  // Walk 1 ends at 1.6 s, walk 2 is sent at 2.6 s (pause 2 s, restart_lead 1 s): standing with
  // nothing queued in between, the COM coming to rest.
  std::size_t standing = 0;
  for (const PlanTick& t : r.plan_ticks)
    if (t.k >= 170 && t.k < 260) standing += t.state == LoopState::Standing && t.queued == 0 ? 1 : 0;
  LONGS_EQUAL(90, static_cast<long>(standing));
  const PlanTick& t = r.plan_ticks.at(259);
  const double v = std::hypot(t.com_vel[0], t.com_vel[1]);
  std::printf("; COM speed %.3g m/s at 2.59 s", v);
  CHECK(v <= kRestSpeed);
  check_slowing(r, 259, "start_stop at rest, standing");
  const SentPlan* second = nullptr;
  for (const SentPlan& p : r.plans)
    if (p.kind == PlanKind::Walk && p.first_index > 1 && second == nullptr) second = &p;
  CHECK(second != nullptr);
  LONGS_EQUAL(10, second->first_index);  // 8 steps and the closing one before it
  LONGS_EQUAL(260, second->tick_sent);
  LONGS_EQUAL(0, second->answer);
  CHECK(r.state_ticks[static_cast<std::size_t>(LoopState::Running)] > 250);  // both walks
}
TEST(PlannerScenarios, StartStopSine) { walk_and_stop("start_stop", {}, kSineSpeed, "start_stop sine"); }

// The planner silent from 0.6 s (no heartbeat, no plan): after the planner timeout (300 ms) the
// loop finishes the steps it has queued (at most 16) and stands on the last two, never further;
// the ZMP stays inside the active region throughout.
// (Before the fix in ControlLoop::on_transition, Running -> Finishing rate-limited the setpoint: it
// lagged the walking ZMP at zmp_slew_m_per_s (0.5 m/s), left the region by 0.06 m at tick 130 and
// the robot fell sideways into a safe stop.)
TEST(PlannerScenarios, SilentPlannerFinishesTheQueuedStepsAndStands) {
  std::vector<std::string> sets = kAtRest;
  sets.push_back("controller.kind=c1");
  sets.push_back("planner.scenario=straight");
  sets.push_back("gait.steps=30");  // the run: 0.25 + 30 x 0.15 = 4.75 s
  const cmpc::sil::HostConfig hc = cmpc_fw_test::paper(sets);
  cmpc::sil::SilOptions o = cmpc_fw_test::quiet();
  o.events = {cmpc_fw_test::event(60, cmpc::sil::SilEvent::Kind::Planner, 0)};
  const SilResult r = cmpc::sil::run_sil(hc, cmpc::sim::ControllerKind::Contingency, o);
  for (std::size_t i = 0; i < r.states_entered.size(); ++i)
    std::printf("%s%s", i ? " > " : "\nsilent planner: states ", cmpc::proto::to_string(r.states_entered[i]));
  check_regions(r, "silent planner");
  LONGS_EQUAL(0, static_cast<long>(r.loop.safe_stop_entries));
  // The states: running, then finishing once the heartbeat is 300 ms old, then standing.
  std::int64_t finishing = -1, standing = -1;
  for (const PlanTick& t : r.plan_ticks) {
    if (finishing < 0 && t.state == LoopState::Finishing) finishing = t.k;
    if (finishing >= 0 && standing < 0 && t.state == LoopState::Standing) standing = t.k;
  }
  std::printf("; finishing from tick %lld, standing from tick %lld", static_cast<long long>(finishing),
              static_cast<long long>(standing));
  CHECK(finishing >= 80 && finishing <= 100);  // the last heartbeat at 0.5 s, the timeout 300 ms
  CHECK(standing > finishing);
  // It walked exactly what was queued when the planner went silent: the last accepted step.
  std::int32_t last = 0;
  for (const SentPlan& p : r.plans) {
    CHECK(p.tick_sent < 60);
    if (p.answer == 0) last = std::max(last, p.first_index + static_cast<std::int32_t>(p.steps.size()) - 1);
  }
  const PlanTick& end = r.plan_ticks.back();
  LONGS_EQUAL(last + 1, end.status.active_step);  // the next step, none queued
  LONGS_EQUAL(0, end.queued);
  CHECK(end.state == LoopState::Standing);
  check_stands(r, "silent planner", kRestSpeed);
}
