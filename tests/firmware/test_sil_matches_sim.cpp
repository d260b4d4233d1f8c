// cmpc-sil (firmware loop + plant node over the in-memory bus) against cmpc-sim run (core's
// controller on the exact plant state) on the paper's sine and random scenarios, C1 and C2:
// the same first infeasible tick, and the same ZMP sequence up to it to the protocol's
// quantisation.
//
// Tolerance 2e-5 m: the bus carries positions and the setpoint at 1 um and velocities at
// 1 um/s, so each tick the controller sees a DCM off by up to ~0.6 um and the plant applies a
// ZMP off by up to 0.5 um; the closed loop (the MPC re-plans from the quantised state every
// tick) keeps the effect at a few um over the run (measured 6e-6 m at most). 2e-5 m is 40
// setpoint quanta: far below any region width (cm), far above rounding.
#include <cmath>
#include <cstdio>
#include <string>

#include "cmpc_sim/closed_loop.hpp"
#include "fw_test_support.hpp"

#include <CppUTest/TestHarness.h>
// After TestHarness.h, which it needs.
#include <CppUTest/MemoryLeakWarningPlugin.h>

namespace {

constexpr double kZmpTolerance = 2e-5;  // m, see above

void compare(const std::string& scenario, cmpc::sim::ControllerKind id) {
  const cmpc::sil::HostConfig hc = cmpc_fw_test::paper({"scenario.kind=" + scenario});
  const cmpc::sil::SilResult sil = cmpc::sil::run_sil(hc, id, cmpc_fw_test::quiet());
  for (int a = 0; a < 2; ++a) {
    const cmpc::Axis axis = a == 0 ? cmpc::Axis::X : cmpc::Axis::Y;
    cmpc::sim::AxisRunOptions ao;
    ao.timing = false;
    const cmpc::sim::AxisRunResult ref = cmpc::sim::run_axis(hc.sim, id, axis, ao);
    const cmpc::sim::AxisRunResult& got = sil.runs[static_cast<std::size_t>(a)];
    const std::string what = scenario + " " + cmpc::sim::to_string(id) + " " + cmpc::sim::axis_name(axis);
    LONGS_EQUAL_TEXT(static_cast<long>(ref.ticks.size()), static_cast<long>(got.ticks.size()), what.c_str());
    CHECK_EQUAL_TEXT(ref.failed, got.failed, what.c_str());
    LONGS_EQUAL_TEXT(static_cast<long>(ref.fail_tick), static_cast<long>(got.fail_tick), what.c_str());
    const std::size_t upto = ref.failed ? static_cast<std::size_t>(ref.fail_tick) : ref.ticks.size();
    double worst = 0.0;
    for (std::size_t i = 0; i < upto; ++i) {
      CHECK_EQUAL_TEXT(ref.ticks[i].outcome == got.ticks[i].outcome, true, what.c_str());
      worst = std::fmax(worst, std::fabs(ref.ticks[i].zmp - got.ticks[i].zmp));
    }
    std::printf("\n%s: %zu ticks compared, first infeasible tick %lld, largest ZMP difference %.3g m", what.c_str(),
                upto, static_cast<long long>(ref.fail_tick), worst);
    CHECK_TEXT(worst <= kZmpTolerance, what.c_str());
    CHECK_TEXT(upto == 0 || worst > 0.0, "quantisation must show: the comparison would be vacuous otherwise");
  }
}

}  // namespace

TEST_GROUP(SilMatchesSim){
  // Host code (config loader statics) that CppUTest would report as leaks; LeakSanitizer checks.
  void setup() override { MemoryLeakWarningPlugin::saveAndDisableNewDeleteOverloads(); }
  void teardown() override { MemoryLeakWarningPlugin::restoreNewDeleteOverloads(); }
};

TEST(SilMatchesSim, SineC1) { compare("sine", cmpc::sim::ControllerKind::Contingency); }
TEST(SilMatchesSim, SineC2) { compare("sine", cmpc::sim::ControllerKind::Regular); }
TEST(SilMatchesSim, RandomC1) { compare("random", cmpc::sim::ControllerKind::Contingency); }
TEST(SilMatchesSim, RandomC2) { compare("random", cmpc::sim::ControllerKind::Regular); }
