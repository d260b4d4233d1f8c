// Timing budget: the loop's compute per tick (drain, decode, fuse, both axes, encode, send) over
// whole sine and random runs, C1 and C2 at the paper's N = 100: p99 below 10 % of the period,
// every tick (max) below the period, and never an iteration-cap hit. Measured on the thread's
// CPU-time clock, so that a preempted tick on a shared machine does not count time it did not
// run; even so, a loaded 2-core CI machine showed a single 3.7 ms tick (cache and TLB refills
// after the other processes ran count as our CPU time), which is why the max gets the period and
// not the 10 %. Sanitizer builds (no NDEBUG) are 10-30x slower by design: p99 gets the period.
#include <cstdio>
#include <string>

#include "cmpc_sil/host_clock.hpp"
#include "fw_test_support.hpp"

#include <CppUTest/TestHarness.h>
// After TestHarness.h, which it needs.
#include <CppUTest/MemoryLeakWarningPlugin.h>

namespace {

#ifdef NDEBUG
constexpr double kBudgetFraction = 0.10;  // p99
constexpr double kMaxFraction = 1.0;
#else
constexpr double kBudgetFraction = 1.0;
constexpr double kMaxFraction = 3.0;
#endif

void check_budget(const std::string& scenario, cmpc::sim::ControllerKind id) {
  const cmpc::sil::HostConfig hc = cmpc_fw_test::paper({"scenario.kind=" + scenario});
  cmpc::sil::ThreadCpuClock cpu;
  cmpc::sil::SilOptions o;
  o.timing_clock = &cpu;
  o.keep_reports = false;
  const cmpc::sil::SilResult r = cmpc::sil::run_sil(hc, id, o);
  const double period_ns = hc.sim.dt() * 1e9;
  std::printf("\n%s %s: %lld ticks, compute median %.1f us, p99 %.1f us, max %.1f us (p99 budget %.0f us), cap hits %llu",
              scenario.c_str(), cmpc::sim::to_string(id), static_cast<long long>(r.ticks),
              static_cast<double>(r.compute_median_ns) / 1e3, static_cast<double>(r.compute_p99_ns) / 1e3,
              static_cast<double>(r.compute_max_ns) / 1e3, kBudgetFraction * period_ns / 1e3,
              static_cast<unsigned long long>(r.iteration_cap_hits));
  CHECK(r.ticks > 100);
  CHECK(r.compute_max_ns > 0);
  CHECK(static_cast<double>(r.compute_p99_ns) < kBudgetFraction * period_ns);
  CHECK(static_cast<double>(r.compute_max_ns) < kMaxFraction * period_ns);
  CHECK_EQUAL(0u, r.iteration_cap_hits);
}

}  // namespace

TEST_GROUP(TimingBudget){
  // Host code (config loader statics) that CppUTest would report as leaks; LeakSanitizer checks.
  void setup() override { MemoryLeakWarningPlugin::saveAndDisableNewDeleteOverloads(); }
  void teardown() override { MemoryLeakWarningPlugin::restoreNewDeleteOverloads(); }
};

TEST(TimingBudget, SineC1) { check_budget("sine", cmpc::sim::ControllerKind::Contingency); }
TEST(TimingBudget, SineC2) { check_budget("sine", cmpc::sim::ControllerKind::Regular); }
TEST(TimingBudget, RandomC1) { check_budget("random", cmpc::sim::ControllerKind::Contingency); }
TEST(TimingBudget, RandomC2) { check_budget("random", cmpc::sim::ControllerKind::Regular); }
