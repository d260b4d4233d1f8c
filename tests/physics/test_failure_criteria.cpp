// The physical failure criterion (docs/formulation.md section 10): each of its parts can fire, and
// the contract's criterion is reported beside it. Each case loosens the other limits so that the
// part under test is the one that sees the fall first.
#include <cmath>
#include <cstdio>

#include "physics_test_support.hpp"

#include <CppUTest/TestHarness.h>
#include <CppUTest/MemoryLeakWarningPlugin.h>

namespace {

using cmpc::physics::FailureKind;
using cmpc::sim::ControllerKind;
using cmpc_physics_test::config;
using cmpc_physics_test::kMonopod;
using cmpc_physics_test::run_once;

// A push along x on the standing monopod, the run long enough for the fall to end on the deck.
const std::vector<std::string> kPush = {"scenario.kind=none", "physics.push_start=0.3",
                                        "physics.push_duration=0.3", "physics.fall_tail=1.5", "run.duration=2.0"};

cmpc::physics::PhysicsRunResult pushed(std::vector<std::string> limits, double force = 40.0) {
  std::vector<std::string> sets = kPush;
  sets.push_back("physics.push_x=" + std::to_string(force));
  sets.insert(sets.end(), limits.begin(), limits.end());
  return run_once(config(sets, kMonopod), ControllerKind::Contingency, false);
}

}  // namespace

TEST_GROUP(FailureCriteria){
  void setup() override { MemoryLeakWarningPlugin::saveAndDisableNewDeleteOverloads(); }
  void teardown() override { MemoryLeakWarningPlugin::restoreNewDeleteOverloads(); }
};

TEST(FailureCriteria, TipFirst) {
  const auto r = pushed({});
  CHECK_TEXT(r.physical.kind == FailureKind::Tipped, r.physical.detail.c_str());
}

TEST(FailureCriteria, HeightDropWhenTiltIsAllowed) {
  const auto r = pushed({"physics.tilt_limit=3.2", "physics.slip_limit=0.5"});
  CHECK_TEXT(r.physical.kind == FailureKind::HeightDrop, r.physical.detail.c_str());
}

TEST(FailureCriteria, BodyContactWhenNothingElseFires) {
  // 8 N: a slow fall (40 N flings the sole along the deck, beyond any slip limit, first).
  const auto r = pushed({"physics.tilt_limit=3.2", "physics.drop_limit=0.25", "physics.slip_limit=0.5"}, 8.0);
  CHECK_TEXT(r.physical.kind == FailureKind::BodyContact, r.physical.detail.c_str());
}

// A slippery deck (friction 0.05) under the random scenario's accelerations (up to 0.75 m/s^2,
// beyond mu g = 0.49 m/s^2): the sole slides.
TEST(FailureCriteria, SlipOnASlipperyDeck) {
  const auto r = run_once(config({"scenario.kind=random", "physics.friction=0.05"}, kMonopod), ControllerKind::Contingency,
                     false);
  CHECK_TEXT(r.physical.kind == FailureKind::Slipped, r.physical.detail.c_str());
}

// The engine's divergence: 1000 N for 50 ms flings the robot; whatever MuJoCo makes of it, a run
// either ends on a named criterion or, when the engine's warnings fire, as diverged and stopped:
// never a silent reset (the run would then go on from the initial state, upright).
TEST(FailureCriteria, NeverASilentReset) {
  const auto r = run_once(config({"scenario.kind=none", "physics.push_x=1000", "physics.push_start=0.3",
                             "physics.push_duration=0.05", "physics.fall_tail=0.7"}, kMonopod),
                     ControllerKind::Contingency, true);
  CHECK(r.physical.failed());
  for (std::size_t i = 1; i < r.samples.size(); ++i) CHECK(r.samples[i].t > r.samples[i - 1].t);
  if (r.physical.kind == FailureKind::Diverged) CHECK(r.stats.warnings > 0);
}

// Both criteria side by side: the random scenario makes the contract fail (first infeasible tick)
// while the monopod's 16 x 9 cm sole keeps it upright: the two are different questions.
TEST(FailureCriteria, ContractAndPhysicalReportedApart) {
  const auto r = run_once(config({"scenario.kind=random"}, kMonopod), ControllerKind::Contingency, false);
  CHECK(r.contract_failed());
  CHECK(r.contract_fail_time() > 0.0);
  CHECK_FALSE(r.physical.failed());
}
