// cmpc-replay of a cmpc-sil log reproduces the loop's setpoints exactly: the log written by the
// lock-step run, read back and fed through a fresh loop on a fake clock, gives the same setpoint
// frames bit for bit, also with bus faults (drops, corruptions, duplicates, reorders) and
// supervisor commands in the log. The lock-step replay (cmpc-replay --lockstep, the log of a
// cmpc-fw-lockstep run) does the same on a log whose ticks are only the plant's bursts.
#include <cmath>
#include <filesystem>
#include <string>
#include <utility>
#include <unistd.h>

#include "cmpc_sil/replay.hpp"
#include "fw_test_support.hpp"

#include <CppUTest/TestHarness.h>
// After TestHarness.h, which it needs.
#include <CppUTest/MemoryLeakWarningPlugin.h>

namespace {

void check(const std::string& scenario, cmpc::sim::ControllerKind id, bool faults) {
  const cmpc::sil::HostConfig hc = cmpc_fw_test::paper({"scenario.kind=" + scenario});
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("cmpc_fw_replay_" + scenario + "_" + std::to_string(static_cast<long>(::getpid())));
  std::filesystem::remove_all(dir);
  cmpc::sil::SilOptions o = cmpc_fw_test::quiet();
  o.out_dir = dir.string();
  if (faults) {
    o.faults.seed = 3;
    o.faults.rate(cmpc::hal::FaultKind::Drop) = 30000;
    o.faults.rate(cmpc::hal::FaultKind::Corrupt) = 30000;
    o.faults.rate(cmpc::hal::FaultKind::Duplicate) = 30000;
    o.faults.rate(cmpc::hal::FaultKind::Reorder) = 30000;
    o.faults.min_gap_frames = 5;
    cmpc::sil::SilEvent e;
    e.k = 50;
    e.kind = cmpc::sil::SilEvent::Kind::Supervisor;
    e.command = cmpc::proto::SupervisorCommand::Disable;
    o.events.push_back(e);
    // The supervisor withdraws its enable and renews it: the walk goes on from tick 60.
    e.k = 55;
    e.kind = cmpc::sil::SilEvent::Kind::EnableRequest;
    e.param = 0;
    o.events.push_back(e);
    e.k = 60;
    e.param = 1;
    o.events.push_back(e);
  }
  const cmpc::sil::SilResult sil = cmpc::sil::run_sil(hc, id, o);
  const auto log = cmpc::sil::read_bus_log((dir / "bus.log").string());
  const cmpc::sil::ReplayResult r = cmpc::sil::replay_log(hc, id, log);
  std::filesystem::remove_all(dir);
  CHECK(r.logged.size() > 50);
  // Setpoints lost on the bus are missing from the log; without faults every one is there.
  if (!faults) CHECK_EQUAL(sil.loop.setpoints_sent, r.logged.size());
  CHECK_EQUAL(sil.loop.setpoints_sent, r.replayed.size());
  // Every setpoint in the log (what reached the bus, duplicates and late ones included) is one the
  // replay sent, to the bit.
  CHECK_EQUAL(0u, r.unmatched);
  CHECK_EQUAL(r.logged.size(), r.compared);
  DOUBLES_EQUAL(0.0, r.max_difference, 0.0);
}

bool is_accel(const cmpc::proto::ProtocolConfig& pc, const cmpc::hal::CanFrame& f) {
  for (std::uint8_t i = 0; i < 4; ++i)
    if (f.id == cmpc::proto::can_id(pc, cmpc::proto::accel_message(i))) return true;
  return false;
}

// A cmpc-sil log as cmpc-plant --lockstep orders its bursts (accelerometers, then RobotStateY
// last), replayed in lock-step: every logged setpoint reproduced. drop_state_at >= 0 removes that
// burst's RobotStateY (a tick the lock-step firmware would not have released).
cmpc::sil::ReplayResult lockstep_replay(long drop_state_at, bool remote_triggers = false) {
  const cmpc::sil::HostConfig hc = cmpc_fw_test::paper({"scenario.kind=sine"});
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("cmpc_fw_replay_lockstep_" + std::to_string(static_cast<long>(::getpid())));
  std::filesystem::remove_all(dir);
  cmpc::sil::SilOptions o = cmpc_fw_test::quiet();
  o.out_dir = dir.string();
  const cmpc::sil::SilResult sil = cmpc::sil::run_sil(hc, cmpc::sim::ControllerKind::Contingency, o);
  auto log = cmpc::sil::read_bus_log((dir / "bus.log").string());
  std::filesystem::remove_all(dir);
  CHECK(sil.loop.setpoints_sent > 50);
  const cmpc::proto::ProtocolConfig& pc = hc.loop.protocol;
  long bursts = 0;
  for (std::size_t i = 0; i < log.size(); ++i) {
    if (!cmpc::proto::is_burst_end(pc, log[i].frame)) continue;
    if (bursts++ == drop_state_at) {
      log.erase(log.begin() + static_cast<long>(i));
      --i;
      continue;
    }
    std::size_t j = i;
    while (j + 1 < log.size() && is_accel(pc, log[j + 1].frame)) {
      std::swap(log[j], log[j + 1]);
      ++j;
    }
    i = j;
  }
  CHECK(bursts > 50);
  if (remote_triggers) {
    // "109#R" (a remote frame with the burst end's identifier) after every frame: never a trigger.
    std::vector<cmpc::hal::TimestampedFrame> with;
    for (const cmpc::hal::TimestampedFrame& f : log) {
      with.push_back(f);
      cmpc::hal::TimestampedFrame r = f;
      r.frame.id = cmpc::proto::can_id(pc, cmpc::proto::kBurstEnd);
      r.frame.flags = cmpc::hal::CanFrame::kRemote;
      r.frame.dlc = 8;
      with.push_back(r);
    }
    log = with;
  }
  return cmpc::sil::replay_log(hc, cmpc::sim::ControllerKind::Contingency, log, true);
}

}  // namespace

TEST_GROUP(ReplayReproducesSil){
  // Host code (config loader statics) that CppUTest would report as leaks; LeakSanitizer checks.
  void setup() override { MemoryLeakWarningPlugin::saveAndDisableNewDeleteOverloads(); }
  void teardown() override { MemoryLeakWarningPlugin::restoreNewDeleteOverloads(); }
};

TEST(ReplayReproducesSil, SineC1) { check("sine", cmpc::sim::ControllerKind::Contingency, false); }
TEST(ReplayReproducesSil, RandomC2) { check("random", cmpc::sim::ControllerKind::Regular, false); }
TEST(ReplayReproducesSil, SineC1WithFaultsAndSupervisor) { check("sine", cmpc::sim::ControllerKind::Contingency, true); }

// A lock-step replay's first tick is cmpc-fw-lockstep's waiting one (no frame yet: no
// setpoint), its last the stop tick: setpoints compared by position.
double lockstep_difference(const cmpc::sil::ReplayResult& r) {
  CHECK(r.logged.size() > 50);
  CHECK_EQUAL(r.logged.size() + 1, r.replayed.size());  // + the stop tick
  double d = 0.0;
  for (std::size_t i = 0; i < r.logged.size() && i < r.replayed.size(); ++i) {
    d = std::fmax(d, std::fabs(r.logged[i].x - r.replayed[i].x));
    d = std::fmax(d, std::fabs(r.logged[i].y - r.replayed[i].y));
  }
  return d;
}

TEST(ReplayReproducesSil, LockstepSineC1) { DOUBLES_EQUAL(0.0, lockstep_difference(lockstep_replay(-1)), 0.0); }

// A remote frame with the burst end's identifier releases no tick (issue 22 class 7).
TEST(ReplayReproducesSil, LockstepRemoteFramesAreNoTrigger) {
  DOUBLES_EQUAL(0.0, lockstep_difference(lockstep_replay(-1, true)), 0.0);
}

// A burst lost from the log shifts every later tick: the replay must show it.
TEST(ReplayReproducesSil, LockstepNoticesALostBurst) {
  const cmpc::sil::ReplayResult r = lockstep_replay(40);
  CHECK_EQUAL(r.logged.size(), r.replayed.size());
  double d = 0.0;
  for (std::size_t i = 0; i < r.logged.size() && i < r.replayed.size(); ++i)
    d = std::fmax(d, std::fabs(r.logged[i].x - r.replayed[i].x) + std::fabs(r.logged[i].y - r.replayed[i].y));
  CHECK(d > 1e-6);
}
