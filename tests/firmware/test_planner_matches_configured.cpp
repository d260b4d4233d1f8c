// The planner's straight walk equals the configured one (issue 18): cmpc-sil's paper sine and
// random runs, C1 and C2, with planner.scenario = straight (the planner node sends the configured
// GaitParams walk as plans: steps 1..16 before tick 0, then one append per step ended) against the
// same runs with the gait configured into the firmware. The wire carries the feet at 0.1 mm and
// the times at 1 ms, exact for the paper's values (multiples of 5 cm and 50 ms): the ZMP
// sequences agree to kZmpTolerance (measured: identical, 0 m) and the first infeasible ticks are
// the same. Where the configured walk is infeasible at tick 0 (random, C1, x), the planner's first
// plan is refused as infeasible at tick 0 (the contract's check of a plan at the tick that takes
// it) and the robot stands: that tick is the configured run's first infeasible tick too. After a
// run's first infeasible tick, appends may be refused as infeasible (random, C2): the queue holds
// steps 1..16 from tick 0, past every horizon of the run, so the regions are unchanged.
// Cost: 8 runs of 1.3 s of robot time, about 0.3 s in host-release.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "fw_test_support.hpp"

#include <CppUTest/TestHarness.h>
// After TestHarness.h, which it needs.
#include <CppUTest/MemoryLeakWarningPlugin.h>

namespace {

constexpr double kZmpTolerance = 1e-9;  // m; measured 0 (the same doubles)

cmpc::sil::SilResult run(const std::string& scenario, cmpc::sim::ControllerKind id, bool planner) {
  std::vector<std::string> sets = {"scenario.kind=" + scenario,
                                   std::string("controller.kind=") + (id == cmpc::sim::ControllerKind::Regular ? "c2" : "c1")};
  if (planner) sets.push_back("planner.scenario=straight");
  const cmpc::sil::HostConfig hc = cmpc_fw_test::paper(sets);
  CHECK(hc.has_planner() == planner);
  return cmpc::sil::run_sil(hc, id, cmpc_fw_test::quiet());
}

void compare(const std::string& scenario, cmpc::sim::ControllerKind id) {
  const cmpc::sil::SilResult cfg = run(scenario, id, false);
  const cmpc::sil::SilResult pln = run(scenario, id, true);
  const std::string what = scenario + " " + cmpc::sim::to_string(id);
  LONGS_EQUAL_TEXT(cfg.ticks, pln.ticks, what.c_str());
  CHECK_TEXT(!pln.plans.empty() && pln.plans[0].tick_sent == 0, what.c_str());
  std::int64_t first_fail = cfg.ticks;
  for (int a = 0; a < 2; ++a) {
    const cmpc::sim::AxisRunResult& c = cfg.runs[static_cast<std::size_t>(a)];
    const std::string w = what + (a == 0 ? " x" : " y");
    if (c.failed) first_fail = std::min<std::int64_t>(first_fail, c.fail_tick);
    if (c.failed && c.fail_tick == 0) {
      // Refused at tick 0 (the robot stands then): the same first infeasible tick. The node sends
      // the walk again later (restart_lead ahead), so the runs differ from there on.
      LONGS_EQUAL_TEXT(static_cast<long>(cmpc::PlanStatus::Infeasible), pln.plans[0].answer, w.c_str());
      LONGS_EQUAL_TEXT(0, static_cast<long>(pln.plans[0].answer_tick), w.c_str());
      CHECK_TEXT(pln.plan_ticks.at(0).state == cmpc::proto::LoopState::Standing, w.c_str());
      std::printf("\n%s: configured walk infeasible at tick 0; the planner's plan refused infeasible at tick %lld",
                  w.c_str(), static_cast<long long>(pln.plans[0].answer_tick));
      return;
    }
  }
  // Every plan accepted until the first infeasible tick; after it an append may be refused as
  // infeasible (the closed form fails at the tick's measurement whatever is appended) -- the
  // queue already holds steps 1..16, past every horizon of the 1.3 s run, so the regions agree.
  int refused_after = 0;
  for (const cmpc::tools::SentPlan& s : pln.plans) {
    if (s.tick_sent < first_fail) LONGS_EQUAL_TEXT(0, s.answer, what.c_str());
    else if (s.answer != 0) {
      LONGS_EQUAL_TEXT(static_cast<long>(cmpc::PlanStatus::Infeasible), s.answer, what.c_str());
      ++refused_after;
    }
  }
  if (refused_after > 0) std::printf("\n%s: %d appends after tick %lld refused infeasible", what.c_str(), refused_after,
                                     static_cast<long long>(first_fail));
  LONGS_EQUAL_TEXT(cfg.ticks, static_cast<long>(pln.state_ticks[static_cast<std::size_t>(cmpc::proto::LoopState::Running)]),
                   what.c_str());
  for (int a = 0; a < 2; ++a) {
    const cmpc::sim::AxisRunResult& c = cfg.runs[static_cast<std::size_t>(a)];
    const cmpc::sim::AxisRunResult& p = pln.runs[static_cast<std::size_t>(a)];
    const std::string w = what + (a == 0 ? " x" : " y");
    CHECK_EQUAL_TEXT(c.failed, p.failed, w.c_str());
    LONGS_EQUAL_TEXT(static_cast<long>(c.fail_tick), static_cast<long>(p.fail_tick), w.c_str());
    LONGS_EQUAL_TEXT(static_cast<long>(c.ticks.size()), static_cast<long>(p.ticks.size()), w.c_str());
    double worst = 0.0, moved = 0.0;
    for (std::size_t i = 0; i < c.ticks.size(); ++i) {
      worst = std::fmax(worst, std::fabs(c.ticks[i].zmp - p.ticks[i].zmp));
      moved = std::fmax(moved, std::fabs(c.ticks[i].zmp - c.ticks[0].zmp));
      CHECK_TEXT(c.ticks[i].outcome == p.ticks[i].outcome, w.c_str());
    }
    std::printf("\n%s: %zu ticks, first infeasible tick %lld, largest ZMP difference %.3g m", w.c_str(), c.ticks.size(),
                static_cast<long long>(c.fail_tick), worst);
    CHECK_TEXT(worst <= kZmpTolerance, w.c_str());
    CHECK_TEXT(moved > 0.01, (w + ": the ZMP walked (a comparison of standing runs would be vacuous)").c_str());
  }
}

}  // namespace

TEST_GROUP(PlannerMatchesConfigured){
  void setup() override { MemoryLeakWarningPlugin::saveAndDisableNewDeleteOverloads(); }
  void teardown() override { MemoryLeakWarningPlugin::restoreNewDeleteOverloads(); }
};

TEST(PlannerMatchesConfigured, SineC1) { compare("sine", cmpc::sim::ControllerKind::Contingency); }
TEST(PlannerMatchesConfigured, SineC2) { compare("sine", cmpc::sim::ControllerKind::Regular); }
TEST(PlannerMatchesConfigured, RandomC1) { compare("random", cmpc::sim::ControllerKind::Contingency); }
TEST(PlannerMatchesConfigured, RandomC2) { compare("random", cmpc::sim::ControllerKind::Regular); }
