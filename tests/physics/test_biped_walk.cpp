// Stage 2: the biped steps on the deck through contact (never a weld), on the firmware's own plan
// (the gait config: footholds and timing), through the firmware loop in lock-step. The walking gait
// is config/physics_walk.toml (T_ss = 0.3 s; the paper's 0.1 s is walked too, see below).
#include <cmath>
#include <cstdio>

#include "cmpc_physics/robot_model.hpp"
#include "physics_test_support.hpp"

#include <CppUTest/TestHarness.h>
#include <CppUTest/MemoryLeakWarningPlugin.h>

namespace {

using cmpc::physics::FailureKind;
using cmpc::sim::ControllerKind;
using cmpc_physics_test::run_once;

cmpc::physics::PhysicsConfig walk(std::vector<std::string> sets) {
  return cmpc::physics::load_physics_config(CMPC_WALK_CONFIG, sets);
}

}  // namespace

TEST_GROUP(BipedWalk){
  void setup() override { MemoryLeakWarningPlugin::saveAndDisableNewDeleteOverloads(); }
  void teardown() override { MemoryLeakWarningPlugin::restoreNewDeleteOverloads(); }
};

// Every step taken, every foot on its planned foothold, landing softly; the contract holds too.
// Tolerances: 5 mm on the footholds (the swing path ends on them; the feet slip under 1 mm on
// friction 1: measured 0.8 mm), 0.05 m/s at touchdown (measured 0.021 m/s), COP within 2 mm RMS of
// the ZMP the soles were asked for (measured 0.70 mm; the largest, 9.9 mm, at touchdowns).
TEST(BipedWalk, UndisturbedWalkCompletesEveryStep) {
  const auto c = walk({"scenario.kind=none"});
  const auto r = run_once(c, ControllerKind::Contingency);
  CHECK_FALSE_TEXT(r.physical.failed(), r.physical.detail.c_str());
  CHECK_FALSE(r.contract_failed());
  LONGS_EQUAL(r.ticks_planned, r.ticks_run);
  cmpc::ZmpRegionPlan<double> plan;
  CHECK(plan.configure(c.host.sim.gait) == cmpc::Status::Ok);
  const int steps = c.host.sim.gait.steps;
  const auto& end = r.samples.back();
  // The last two footholds: landing(steps) and landing(steps - 1); foot 0 is the right one.
  int seen = 0;
  for (int s : {steps, steps - 1}) {
    const double x = plan.landing(s, cmpc::Axis::X), y = plan.landing(s, cmpc::Axis::Y);
    for (int f = 0; f < 2; ++f)
      if (std::hypot(end.foot[f][0] - x, end.foot[f][1] - y) < 0.005) ++seen;
  }
  LONGS_EQUAL(2, seen);
  // Lift-offs counted from the shares: a foot's share goes to 0 once per step it swings.
  int swings = 0;
  for (std::size_t i = 1; i < r.samples.size(); ++i)
    for (int f = 0; f < 2; ++f)
      if (r.samples[i - 1].share[f] > 0.0 && r.samples[i].share[f] == 0.0 && r.samples[i].phase == 1) ++swings;
  LONGS_EQUAL(steps, swings);
  const double rms = std::sqrt(r.stats.sum_sq_cop_error / static_cast<double>(r.stats.cop_samples));
  std::printf("\nwalk: %d steps, touchdown speed <= %.3f m/s, COP - ZMP rms %.2f mm (max %.2f), LIP gap <= %.1f mm",
              swings, r.stats.max_touchdown_speed, 1e3 * rms, 1e3 * r.stats.max_cop_error, 1e3 * r.stats.max_lip_gap);
  CHECK(r.stats.max_touchdown_speed < 0.05);
  CHECK(rms < 2e-3);
}

// The paper's sine scenario with C1, on the walking gait and on the paper's own (T_ss = 0.1 s):
// both walks end upright (the paper's gait breaks the contract, measured at t = 0.50 s, not the robot).
TEST(BipedWalk, PaperSineWithC1Completes) {
  for (const char* file : {CMPC_WALK_CONFIG, CMPC_PAPER_CONFIG}) {
    const auto r = run_once(cmpc::physics::load_physics_config(file, {"scenario.kind=sine"}), ControllerKind::Contingency, false);
    CHECK_FALSE_TEXT(r.physical.failed(), r.physical.detail.c_str());
    LONGS_EQUAL(r.ticks_planned, r.ticks_run);
  }
}

// A margin disturbance of 3.1 m/s^2 on y (A = 5 cm at 1.25 Hz): the robot falls, the criterion
// says so, the run stops fall_tail after it.
TEST(BipedWalk, LargeDisturbanceIsADetectedFall) {
  const auto r = run_once(walk({"scenario.kind=margin", "scenario.axis=y", "scenario.A=0.05"}), ControllerKind::Contingency,
                          false);
  CHECK(r.physical.failed());
  CHECK(r.physical.kind != FailureKind::Diverged);
  CHECK(r.ticks_run < r.ticks_planned);
  CHECK(r.contract_failed());
}

TEST(BipedWalk, DeterministicForOneBinary) {
  const auto c = walk({"scenario.kind=random"});
  const auto a = run_once(c, ControllerKind::Regular, false);
  const auto b = run_once(c, ControllerKind::Regular, false);
  CHECK(a.hash == b.hash);
  CHECK(a.physical.kind == b.physical.kind);
}

// Stance is contact: the model has no equality constraint (weld) of any kind.
TEST(BipedWalk, StanceIsContactNeverAWeld) {
  const auto c = walk({});
  const std::string xml = cmpc::physics::robot_mjcf(c, cmpc::physics::robot_geometry(c));
  CHECK(xml.find("<equality") == std::string::npos);
  CHECK(xml.find("weld") == std::string::npos);
  CHECK(xml.find("sole1") != std::string::npos);
}
