// Stage 1: the firmware loop in lock-step with the MuJoCo monopod (one telescoping leg, a 2-DOF
// ankle and a 16 x 9 cm sole on the actuated deck). The commanded ZMP comes out as the COP measured
// from the contact forces; a push the sole cannot hold tips the foot, and the criterion sees it.
//
// Tolerance 1 mm on |COP - commanded ZMP|: the ankle torques come from the foot's full moment
// balance, exact for a point-mass torso on massless legs; the legs' 0.1 kg, the torso's rotational
// inertia and contact compliance (solref 0.004 s) make the rest: measured 0.42 mm (sine) and
// 0.62 mm (random) at most with C1 (cmpc-physics run, summary.txt cop_error_max_m).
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

constexpr double kCopTolerance = 1e-3;  // m, see above

void cop_tracks_zmp(const std::string& scenario, ControllerKind id) {
  const auto c = config({"scenario.kind=" + scenario}, kMonopod);
  const auto r = run_once(c, id);
  const std::string what = scenario + " " + cmpc::sim::to_string(id);
  CHECK_FALSE_TEXT(r.physical.failed(), (what + ": " + r.physical.detail).c_str());
  LONGS_EQUAL_TEXT(r.ticks_planned, r.ticks_run, what.c_str());
  double worst = 0.0, deck_acc = 0.0, deck_err = 0.0;
  long compared = 0;
  for (const auto& s : r.samples) {
    deck_acc = std::fmax(deck_acc, std::hypot(s.deck_acc_ref[0], s.deck_acc_ref[1]));
    if (s.t > 0.05) deck_err = std::fmax(deck_err, std::hypot(s.deck_acc[0] - s.deck_acc_ref[0], s.deck_acc[1] - s.deck_acc_ref[1]));
    if (s.t < 0.05 || s.clamped) continue;
    worst = std::fmax(worst, std::hypot(s.cop[0] - s.zmp_cmd[0], s.cop[1] - s.zmp_cmd[1]));
    ++compared;
  }
  std::printf("\n%s: %ld steps compared, |COP - ZMP| <= %.3f mm, deck acceleration up to %.3f m/s^2 (tracked to %.2e)",
              what.c_str(), compared, 1e3 * worst, deck_acc, deck_err);
  CHECK_TEXT(compared > 1000, "nothing compared would be a pass");
  CHECK_TEXT(worst <= kCopTolerance, what.c_str());
  CHECK_TEXT(worst > 0.0, "an exact zero would mean the COP is not measured");
  CHECK_TEXT(deck_acc > 0.1, "the deck must move");
  CHECK_TEXT(deck_err < 0.01, "the deck's accelerometer must read the scenario's acceleration");
}

}  // namespace

TEST_GROUP(Stage1ZmpPlant){
  void setup() override { MemoryLeakWarningPlugin::saveAndDisableNewDeleteOverloads(); }
  void teardown() override { MemoryLeakWarningPlugin::restoreNewDeleteOverloads(); }
};

TEST(Stage1ZmpPlant, CopTracksZmpSineC1) { cop_tracks_zmp("sine", ControllerKind::Contingency); }
TEST(Stage1ZmpPlant, CopTracksZmpRandomC2) { cop_tracks_zmp("random", ControllerKind::Regular); }

// 25 N on the 4.9 kg robot for 0.2 s: the moment it adds (25 N x 0.26 m) needs a COP 13 cm from the
// torso's line, beyond the 8 cm half-sole: the stabiliser runs out of sole and the foot tips.
// 1 N for 0.2 s (0.04 m/s, 6.6 mm of DCM) is held. (5 N, 33 mm of DCM, is not: the firmware keeps
// the ZMP in the plan's 2 x 2 cm region, cannot bring that DCM back, and the robot falls although
// the sole could have held it; the study's physical margins measure exactly this.)
TEST(Stage1ZmpPlant, PushBeyondTheFootTips) {
  const auto hard = run_once(config({"scenario.kind=none", "physics.push_x=25", "physics.push_start=0.5",
                                "physics.push_duration=0.2"}, kMonopod), ControllerKind::Contingency);
  CHECK_TEXT(hard.physical.kind == FailureKind::Tipped, hard.physical.detail.c_str());
  CHECK(hard.physical.time > 0.5 && hard.physical.time < 1.0);
  CHECK(hard.stats.clamped_steps > 0);  // the stabiliser ran out of sole first
  const auto soft = run_once(config({"scenario.kind=none", "physics.push_x=1", "physics.push_start=0.5",
                                "physics.push_duration=0.2"}, kMonopod), ControllerKind::Contingency);
  CHECK_FALSE_TEXT(soft.physical.failed(), soft.physical.detail.c_str());
  CHECK(soft.stats.max_tilt < 0.02);
}

TEST(Stage1ZmpPlant, DeterministicForOneBinary) {
  const auto c = config({"scenario.kind=random"}, kMonopod);
  const auto a = run_once(c, ControllerKind::Contingency, false), b = run_once(c, ControllerKind::Contingency, false);
  CHECK(a.hash == b.hash);
  CHECK(a.ticks_run == b.ticks_run);
}
