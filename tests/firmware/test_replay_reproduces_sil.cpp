// cmpc-replay of a cmpc-sil log reproduces the loop's setpoints exactly: the log written by the
// lock-step run, read back and fed through a fresh loop on a fake clock, gives the same setpoint
// frames bit for bit, also with bus faults (drops, corruptions, duplicates, reorders) and
// supervisor commands in the log.
#include <filesystem>
#include <string>
#include <unistd.h>

#include "cmpc_sil/replay.hpp"
#include "fw_test_support.hpp"

#include <CppUTest/TestHarness.h>
// After TestHarness.h, which it needs.
#include <CppUTest/MemoryLeakWarningPlugin.h>

namespace {

void check(const std::string& scenario, cmpc::sim::ControllerId id, bool faults) {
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
    e.k = 60;
    e.command = cmpc::proto::SupervisorCommand::Enable;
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

}  // namespace

TEST_GROUP(ReplayReproducesSil){
  // Host code (config loader statics) that CppUTest would report as leaks; LeakSanitizer checks.
  void setup() override { MemoryLeakWarningPlugin::saveAndDisableNewDeleteOverloads(); }
  void teardown() override { MemoryLeakWarningPlugin::restoreNewDeleteOverloads(); }
};

TEST(ReplayReproducesSil, SineC1) { check("sine", cmpc::sim::ControllerId::C1, false); }
TEST(ReplayReproducesSil, RandomC2) { check("random", cmpc::sim::ControllerId::C2, false); }
TEST(ReplayReproducesSil, SineC1WithFaultsAndSupervisor) { check("sine", cmpc::sim::ControllerId::C1, true); }
