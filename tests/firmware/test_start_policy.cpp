// The firmware's start policy (robot config [start], firmware/include/cmpc_fw/start_gate.hpp) in
// cmpc-sil runs of the paper's random disturbance (bounds 0.5 m/s^2 on x, 0.75 on y), where C1's
// tick 0 is infeasible with the stated T_init = 0.25 s (results/report.md, "The t = 0 feasibility
// limit of C1"):
// - wait: the loop starts the gait with the initial double stance extended by the simulator's
//   certified wait (tools/sim/src/start_policy.cpp, the same certificate), its first walking tick
//   is feasible on both axes, and the first step comes after the wait;
// - refuse (and a wait longer than max_wait): the loop stays in Standby, never sends a setpoint,
//   and the certificate is on the bus (ControllerDiagnostics pages start_*);
// - none: the loop starts at tick 0 as before and computes nothing.
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <string>

#include "cmpc_fw/control_loop.hpp"
#include "cmpc_sil/replay.hpp"
#include "cmpc_sim/start_policy.hpp"
#include "fw_test_support.hpp"

#include <CppUTest/TestHarness.h>
// After TestHarness.h, which it needs.
#include <CppUTest/MemoryLeakWarningPlugin.h>

namespace fw = cmpc::fw;
namespace proto = cmpc::proto;
using cmpc::TickOutcome;
using cmpc::sim::ControllerKind;

namespace {

// The last value each start page carried on the bus, and whether a setpoint frame was there.
struct BusStart {
  bool seen[proto::kDiagnosticPageCount] = {};
  std::uint64_t value[proto::kDiagnosticPageCount] = {};
  int setpoint_frames = 0;
};

BusStart read_bus(const std::string& path) {
  BusStart b;
  for (const cmpc::hal::TimestampedFrame& f : cmpc::sil::read_bus_log(path)) {
    proto::DecodedFrame d;
    if (proto::decode(proto::ProtocolConfig{}, f.frame, d) != proto::DecodeStatus::Ok) continue;
    proto::ControllerDiagnosticsMsg dm;
    if (proto::unpack(d, dm)) {
      b.seen[static_cast<int>(dm.page)] = true;
      b.value[static_cast<int>(dm.page)] = dm.value;
    }
    if (d.message == proto::Message::ZmpSetpoint) ++b.setpoint_frames;
  }
  return b;
}

double page_value(const BusStart& b, proto::DiagnosticPage p) {
  CHECK(b.seen[static_cast<int>(p)]);
  return static_cast<double>(proto::diagnostic_signed_raw(p, b.value[static_cast<int>(p)])) *
         proto::diagnostic_page_spec(p).scale;
}

std::string temp_dir(const char* name) {
  const std::filesystem::path d =
      std::filesystem::temp_directory_path() / (std::string(name) + "_" + std::to_string(static_cast<long>(::getpid())));
  std::filesystem::remove_all(d);
  return d.string();
}

// The walk never left the states that send nothing, and nothing reached the robot.
void check_never_walked(const cmpc::sil::SilResult& r) {
  for (const fw::TickReport& t : r.reports) CHECK(!fw::sends_setpoint(t.state));
  CHECK(!r.reports.empty());
  CHECK_EQUAL(0u, r.loop.setpoints_sent);
  for (const cmpc::sil::ReceivedSetpoint& s : r.received) CHECK_FALSE(s.got);
}

}  // namespace

TEST_GROUP(StartPolicy){
  // Host code (config loader statics) that CppUTest would report as leaks; LeakSanitizer checks.
  void setup() override { MemoryLeakWarningPlugin::saveAndDisableNewDeleteOverloads(); }
  void teardown() override { MemoryLeakWarningPlugin::restoreNewDeleteOverloads(); }
};

TEST(StartPolicy, WaitStartsAfterTheCertifiedWaitWithAFeasibleFirstTick) {
  const cmpc::sil::HostConfig hc = cmpc_fw_test::paper({"scenario.kind=random", "start.policy=wait"});
  CHECK(hc.loop.start_policy == fw::StartPolicy::Wait);
  const cmpc::sim::StartDecision d = cmpc::sim::decide_start(hc.sim);
  CHECK_FALSE(d.refused);
  CHECK(d.wait_ticks > 0);
  const cmpc::sil::SilResult r = cmpc::sil::run_sil(hc, ControllerKind::Contingency, cmpc_fw_test::quiet());
  // The firmware's certificate is the simulator's, to the tick and to the bit of T_init.
  CHECK(r.start.verdict == fw::StartVerdict::Wait);
  LONGS_EQUAL(d.wait_ticks, r.start.wait_ticks);
  DOUBLES_EQUAL(d.T_init, r.start.T_init, 0.0);
  DOUBLES_EQUAL(d.wait, r.start.wait_s, 1e-12);
  // The walk starts on the enable (tick 0 of the lock-step run) and that tick is feasible.
  const std::int64_t k0 = cmpc_fw_test::first_in(r, fw::LoopState::Running);
  LONGS_EQUAL(0, k0);
  for (int a = 0; a < 2; ++a) {
    CHECK(r.reports[0].ran[a]);
    CHECK_TEXT(r.reports[0].outcome[a] == TickOutcome::HardSolved, to_string(r.reports[0].outcome[a]));
  }
  // The initial double stance lasts the certified T_init: slice 0's box on y is the feet's hull
  // until then, one foot's box at the first tick after it.
  const auto& y = r.runs[1].ticks;
  const double hull = y[0].region_hi - y[0].region_lo;
  const auto first_step = static_cast<std::size_t>(d.T_init / hc.sim.dt() + 0.5);
  CHECK(first_step < y.size());
  for (std::size_t k = 0; k < first_step; ++k) DOUBLES_EQUAL(hull, y[k].region_hi - y[k].region_lo, 1e-12);
  CHECK(y[first_step].region_hi - y[first_step].region_lo < hull - 1e-3);
  // The run lasts the wait longer than the same run without the policy, whose tick 0 on x is not
  // feasible (the limit the wait removes) and which computes no certificate.
  const cmpc::sil::SilResult n =
      cmpc::sil::run_sil(cmpc_fw_test::paper({"scenario.kind=random"}), ControllerKind::Contingency, cmpc_fw_test::quiet());
  CHECK(n.start.verdict == fw::StartVerdict::NotChecked);
  LONGS_EQUAL(0, cmpc_fw_test::first_in(n, fw::LoopState::Running));
  CHECK(n.reports[0].outcome[0] != TickOutcome::HardSolved);
  LONGS_EQUAL(n.ticks + d.wait_ticks, r.ticks);
}

TEST(StartPolicy, RefuseReportsTheCertificateOnTheBusAndNeverWalks) {
  const cmpc::sil::HostConfig hc = cmpc_fw_test::paper({"scenario.kind=random", "start.policy=refuse"});
  const cmpc::sim::StartDecision d = cmpc::sim::decide_start(hc.sim);
  CHECK(d.refused);
  cmpc::sil::SilOptions o = cmpc_fw_test::quiet();
  o.out_dir = temp_dir("cmpc_fw_start_refuse");
  const cmpc::sil::SilResult r = cmpc::sil::run_sil(hc, ControllerKind::Contingency, o);
  const BusStart bus = read_bus(o.out_dir + "/bus.log");
  std::filesystem::remove_all(o.out_dir);
  check_never_walked(r);
  for (std::size_t k = 1; k < r.reports.size(); ++k) CHECK(r.reports[k].state == fw::LoopState::Standby);
  LONGS_EQUAL(0, bus.setpoint_frames);
  CHECK(r.start.verdict == fw::StartVerdict::Refused);
  LONGS_EQUAL(d.wait_ticks, r.start.wait_ticks);
  // On the bus, in the pages' units: refused, the wait it would need (s), and the certifiable
  // bounds per axis (1e-5 m/s^2, towards zero), the paper's a_max = 0.5 beyond x's.
  DOUBLES_EQUAL(static_cast<double>(fw::StartVerdict::Refused), page_value(bus, proto::DiagnosticPage::StartVerdict), 0.0);
  DOUBLES_EQUAL(d.wait, page_value(bus, proto::DiagnosticPage::StartWait), 5e-4);
  const double a_max_x = page_value(bus, proto::DiagnosticPage::StartAMaxX);
  CHECK(d.cert[0].a_max.kind == cmpc::LimitKind::Limited);
  DOUBLES_EQUAL(d.cert[0].a_max.value, a_max_x, 1e-5);
  CHECK(a_max_x <= d.cert[0].a_max.value);
  CHECK(a_max_x < hc.loop.axis[0].bounds.a_max);
  const proto::DiagnosticPage min_pages[2] = {proto::DiagnosticPage::StartAMinX, proto::DiagnosticPage::StartAMinY};
  for (int a = 0; a < 2; ++a) {
    if (d.cert[a].a_min.kind != cmpc::LimitKind::Limited) continue;
    DOUBLES_EQUAL(d.cert[a].a_min.value, page_value(bus, min_pages[a]), 1e-5);
  }
  if (d.cert[1].a_max.kind == cmpc::LimitKind::Limited)
    DOUBLES_EQUAL(d.cert[1].a_max.value, page_value(bus, proto::DiagnosticPage::StartAMaxY), 1e-5);
}

TEST(StartPolicy, AWaitLongerThanMaxWaitIsRefused) {
  const cmpc::sil::HostConfig hc =
      cmpc_fw_test::paper({"scenario.kind=random", "start.policy=wait", "start.max_wait=0.03"});
  const cmpc::sim::StartDecision d = cmpc::sim::decide_start(hc.sim);
  CHECK_TEXT(d.refused, d.text.c_str());
  CHECK(d.wait > 0.03);
  const cmpc::sil::SilResult r = cmpc::sil::run_sil(hc, ControllerKind::Contingency, cmpc_fw_test::quiet());
  CHECK(r.start.verdict == fw::StartVerdict::Refused);
  LONGS_EQUAL(d.wait_ticks, r.start.wait_ticks);
  DOUBLES_EQUAL(hc.sim.gait.T_init, r.start.T_init, 0.0);  // the stance stays the configured one
  check_never_walked(r);
}

TEST(StartPolicy, NoneStartsAtOnceAndComputesNothing) {
  // The default: the sine run starts at tick 0 with the configured stance, no certificate.
  const cmpc::sil::HostConfig hc = cmpc_fw_test::paper({"scenario.kind=sine"});
  CHECK(hc.loop.start_policy == fw::StartPolicy::None);
  cmpc::sil::SilOptions o = cmpc_fw_test::quiet();
  o.out_dir = temp_dir("cmpc_fw_start_none");
  const cmpc::sil::SilResult r = cmpc::sil::run_sil(hc, ControllerKind::Contingency, o);
  const BusStart bus = read_bus(o.out_dir + "/bus.log");
  std::filesystem::remove_all(o.out_dir);
  CHECK(r.start.verdict == fw::StartVerdict::NotChecked);
  LONGS_EQUAL(0, cmpc_fw_test::first_in(r, fw::LoopState::Running));
  CHECK(bus.setpoint_frames > 0);
  DOUBLES_EQUAL(0.0, page_value(bus, proto::DiagnosticPage::StartVerdict), 0.0);
  CHECK_EQUAL(proto::kStartLimitNone,
              proto::diagnostic_signed_raw(proto::DiagnosticPage::StartAMaxX,
                                           bus.value[static_cast<int>(proto::DiagnosticPage::StartAMaxX)]));
}
