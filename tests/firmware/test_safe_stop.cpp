// The safe stop (policy FreezeGait, firmware/include/cmpc_fw/safe_stop.hpp) and the rate limit on
// every change of the setpoint's source: it stops and stays, whatever the bus does.
#include <cmath>
#include <cstdint>
#include <cstdio>

#include "cmpc_fw/control_loop.hpp"
#include "fw_test_support.hpp"

#include <CppUTest/TestHarness.h>
// After TestHarness.h, which it needs.
#include <CppUTest/MemoryLeakWarningPlugin.h>

using cmpc::sil::SilEvent;
using cmpc::sim::ControllerKind;
namespace fw = cmpc::fw;
namespace proto = cmpc::proto;
using cmpc_fw_test::event;
using cmpc_fw_test::first_in;
using cmpc_fw_test::supervisor;
using fw::LoopState;

namespace {

constexpr std::int64_t kMs = 1000000;

// The largest move of the sent setpoint between consecutive sending ticks in [from, to).
double largest_step(const cmpc::sil::SilResult& r, std::size_t from, std::size_t to) {
  double m = 0.0;
  for (std::size_t k = from + 1; k < to && k < r.reports.size(); ++k)
    for (int a = 0; a < 2; ++a) m = std::fmax(m, std::fabs(r.reports[k].zmp[a] - r.reports[k - 1].zmp[a]));
  return m;
}

}  // namespace

TEST_GROUP(SafeStop){
  void setup() override { MemoryLeakWarningPlugin::saveAndDisableNewDeleteOverloads(); }
  void teardown() override { MemoryLeakWarningPlugin::restoreNewDeleteOverloads(); }
};

// Every frame of the plant node (state, accelerometers, heartbeat) stops at tick 60 for good: the
// loop enters a safe stop 50 ms later, slews the ZMP to the centre of the support the feet gave
// then and keeps it there, bit for bit, for 10 s with no state at all.
TEST(SafeStop, HoldsStillForTenSecondsWithNoState) {
  const cmpc::sil::HostConfig hc = cmpc_fw_test::paper({"scenario.kind=sine", "run.duration=12"});
  cmpc::sil::SilOptions o = cmpc_fw_test::quiet();
  o.events = {event(60, SilEvent::Kind::StopPlant, 60000 * kMs)};
  const cmpc::sil::SilResult r = cmpc::sil::run_sil(hc, ControllerKind::Contingency, o);
  // Last state at 0.59 s; older than 50 ms at tick 65.
  const std::int64_t entry = first_in(r, LoopState::SafeStop);
  LONGS_EQUAL(65, entry);
  CHECK(r.reports[static_cast<std::size_t>(entry)].latched & proto::kLatchedStateLost);
  cmpc::ZmpRegionPlan<double> plan;
  CHECK(plan.configure(hc.loop.gait) == cmpc::Status::Ok);
  const double step = hc.loop.zmp_slew_m_per_s * 0.01;
  const auto e = static_cast<std::size_t>(entry);
  CHECK(largest_step(r, e - 1, r.reports.size()) <= step + 1e-12);
  for (int a = 0; a < 2; ++a) {
    // The gait clock froze at entry: the support of t = 0.65 s.
    const double centre = fw::stop_support(plan, 0.65, a == 0 ? cmpc::Axis::X : cmpc::Axis::Y).centre();
    for (std::size_t k = e + 50; k < e + 50 + 1000; ++k) {
      CHECK(r.reports[k].state == LoopState::SafeStop);
      DOUBLES_EQUAL(centre, r.reports[k].zmp[a], 0.0);
      CHECK(r.reports[k].setpoint_sent);
      LONGS_EQUAL(65, r.reports[k].k);
    }
  }
  CHECK_EQUAL(1u, r.loop.safe_stop_entries);
}

// The old behaviour, only when asked for: the current region's centre while the plan runs on.
TEST(SafeStop, FollowPlanIsTheOldBehaviourOnRequest) {
  cmpc::sil::HostConfig hc = cmpc_fw_test::paper({"scenario.kind=sine", "run.duration=4"});
  hc.loop.safe_stop_policy = fw::SafeStopPolicy::FollowPlan;
  cmpc::sil::SilOptions o = cmpc_fw_test::quiet();
  o.events = {event(60, SilEvent::Kind::StopPlant, 60000 * kMs)};
  const cmpc::sil::SilResult r = cmpc::sil::run_sil(hc, ControllerKind::Contingency, o);
  CHECK(r.reports.back().state == LoopState::SafeStop);
  CHECK(r.reports.back().zmp[0] > 0.5);  // walked on, open loop
  CHECK(r.reports.back().k > 300);
}

// Entering the safe stop and leaving it after a reset: both rate-limited. Three overruns in a row
// early in the initial double stance (ticks 2..4) stop the robot where it can still be balanced
// over both feet; the reset at tick 90 resumes the walk from the frozen gait clock.
TEST(SafeStop, EntryAndResetAreRateLimited) {
  const cmpc::sil::HostConfig hc = cmpc_fw_test::paper({"scenario.kind=sine", "run.duration=2"});
  cmpc::sil::SilOptions o = cmpc_fw_test::quiet();
  SilEvent reset = event(90, SilEvent::Kind::Supervisor);
  reset.command = proto::SupervisorCommand::ResetFaults;
  o.events = {event(2, SilEvent::Kind::StallFirmware, 12 * kMs), event(3, SilEvent::Kind::StallFirmware, 12 * kMs),
              event(4, SilEvent::Kind::StallFirmware, 12 * kMs), reset};
  const cmpc::sil::SilResult r = cmpc::sil::run_sil(hc, ControllerKind::Contingency, o);
  LONGS_EQUAL(5, first_in(r, LoopState::SafeStop));
  CHECK(r.reports[5].latched & proto::kLatchedOverruns);
  CHECK(r.reports[89].state == LoopState::SafeStop);
  CHECK(r.reports[90].state == LoopState::Running);
  LONGS_EQUAL(5, r.reports[90].k);  // the walk resumes where it stopped
  const double step = hc.loop.zmp_slew_m_per_s * 0.01;
  CHECK(largest_step(r, 4, 90) <= step + 1e-12);
  // Balanced meanwhile: the COM within the feet's hull, nearly still, at the reset.
  cmpc::ZmpRegionPlan<double> plan;
  CHECK(plan.configure(hc.loop.gait) == cmpc::Status::Ok);
  for (int a = 0; a < 2; ++a) {
    const cmpc::Interval<double> support = fw::stop_support(plan, 0.05, a == 0 ? cmpc::Axis::X : cmpc::Axis::Y);
    const cmpc::sim::TickRecord& at = r.runs[static_cast<std::size_t>(a)].ticks[89];
    CHECK(at.com >= support.lo && at.com <= support.hi);
    CHECK(std::fabs(at.com_vel) < 0.01);
  }
  // After the reset: slewing from the safe stop's setpoint until the controller's is reached.
  std::size_t caught = 90;
  while (caught < r.reports.size() && (r.reports[caught].flags & proto::kFaultSlewing)) ++caught;
  CHECK(caught > 90);  // the controller's first setpoint was more than one step away
  CHECK(caught < r.reports.size());
  CHECK(largest_step(r, 89, caught + 1) <= step + 1e-12);
  for (int a = 0; a < 2; ++a) DOUBLES_EQUAL(r.reports[caught].target[a], r.reports[caught].zmp[a], 0.0);
  CHECK_EQUAL(1u, r.loop.resets);
  CHECK(r.reports[90].latched == 0);
}

// Two ticks without a state: Holding (the setpoint held, Hold set in the frame), then back to
// Running through the rate limit.
TEST(SafeStop, HoldThenRunIsRateLimitedAndFlaggedInTheFrame) {
  const cmpc::sil::HostConfig hc = cmpc_fw_test::paper({"scenario.kind=sine"});
  cmpc::sil::SilOptions o = cmpc_fw_test::quiet();
  o.events = {event(40, SilEvent::Kind::StopPlant, 30 * kMs)};
  const cmpc::sil::SilResult r = cmpc::sil::run_sil(hc, ControllerKind::Contingency, o);
  // Tick 40 still has the state of tick 39 (10 ms old, within 1.5 periods): running.
  CHECK(r.reports[40].state == LoopState::Running);
  CHECK_FALSE(r.received[40].setpoint.hold);
  for (std::size_t k = 41; k <= 42; ++k) {
    CHECK(r.reports[k].state == LoopState::Holding);
    CHECK(r.reports[k].flags & proto::kFaultStateStale);
    CHECK(r.received[k].got && r.received[k].setpoint.hold);
    for (int a = 0; a < 2; ++a) DOUBLES_EQUAL(r.reports[40].zmp[a], r.reports[k].zmp[a], 0.0);
  }
  CHECK(r.reports[43].state == LoopState::Running);
  CHECK_FALSE(r.received[43].setpoint.hold);
  const double step = hc.loop.zmp_slew_m_per_s * 0.01;
  std::size_t caught = 43;
  while (caught < r.reports.size() && (r.reports[caught].flags & proto::kFaultSlewing)) ++caught;
  CHECK(largest_step(r, 42, caught + 1) <= step + 1e-12);
  CHECK_EQUAL(2u, r.loop.holding_ticks);
  CHECK_EQUAL(0u, r.loop.safe_stop_entries);
}

// The support a safe stop aims at: both feet in a double stance, the stance foot in a single one.
TEST(SafeStop, SupportIsTheFeetOnTheGround) {
  cmpc::ZmpRegionPlan<double> plan;
  cmpc::GaitParams<double> g;  // s_x 0.05, s_y 0.10, feet 0.02, T_init 0.25, T_ss 0.10, T_ds 0.05
  CHECK(plan.configure(g) == cmpc::Status::Ok);
  // Initial double stance: feet at y = +-0.05, x = 0.
  const auto y0 = fw::stop_support(plan, 0.1, cmpc::Axis::Y);
  DOUBLES_EQUAL(-0.06, y0.lo, 1e-15);
  DOUBLES_EQUAL(0.06, y0.hi, 1e-15);
  // Step 1's single stance (t in [0.25, 0.35)): the stance foot only.
  const auto y1 = fw::stop_support(plan, 0.3, cmpc::Axis::Y);
  DOUBLES_EQUAL(0.02, y1.hi - y1.lo, 1e-15);
  DOUBLES_EQUAL(plan.landing(0, cmpc::Axis::Y), y1.centre(), 1e-15);
  // Step 1's double stance (t in [0.35, 0.40)): the hull of both feet, centred between them.
  const auto x2 = fw::stop_support(plan, 0.37, cmpc::Axis::X);
  DOUBLES_EQUAL(0.025, x2.centre(), 1e-15);
  DOUBLES_EQUAL(0.07, x2.hi - x2.lo, 1e-15);
  const auto y2 = fw::stop_support(plan, 0.37, cmpc::Axis::Y);
  DOUBLES_EQUAL(0.0, y2.centre(), 1e-15);
  // The slew and the balance law.
  DOUBLES_EQUAL(0.105, fw::slew(0.1, 0.2, 0.005), 1e-15);
  DOUBLES_EQUAL(0.095, fw::slew(0.1, -0.2, 0.005), 1e-15);
  DOUBLES_EQUAL(0.101, fw::slew(0.1, 0.101, 0.005), 0.0);
  const cmpc::Interval<double> box{-0.01, 0.01};
  DOUBLES_EQUAL(0.0, fw::balance_zmp(0.0, 0.0, 0.0, 6.0, 6.0, box), 0.0);  // standing still over the centre
  DOUBLES_EQUAL(0.01, fw::balance_zmp(0.05, 0.0, 0.0, 6.0, 6.0, box), 0.0);  // clamped to the support
  DOUBLES_EQUAL(-0.01, fw::balance_zmp(std::nan(""), 0.0, 0.0, 6.0, 6.0, box), 0.0);  // never non-finite
}
