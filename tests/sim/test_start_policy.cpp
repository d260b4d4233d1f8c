// The start policy of the simulator (config [start], contract section 11.4):
// - `none` (the default) leaves every output byte-identical: the scenario CSVs, a margin search and
//   the effective configuration, with the key absent or set; `wait` changes them (so the comparison
//   can fail);
// - `wait` on the paper's random scenario starts after the certified wait, and its first tick is
//   feasible where the stated T_init's is not;
// - `refuse` never starts it (no tick runs), and starts a certified one as `none` does;
// - a wait longer than start.max_wait is refused; bad values name their key.
#include <string>
#include <vector>

#include "cmpc_sim/margins.hpp"
#include "cmpc_sim/scenario_runner.hpp"
#include "cmpc_sim/start_policy.hpp"

#include "sim_test_support.hpp"  // last: CppUTest redefines new

using namespace cmpc::sim;
using cmpc::Axis;

TEST_GROUP(StartPolicy) {
  void setup() override { sim_test::HostHeap::setup(); }
  void teardown() override { sim_test::HostHeap::teardown(); }
};

namespace {

// Every file of one scenario run, concatenated with its name (timing off: byte-reproducible).
std::string scenario_outputs(const std::vector<std::string>& sets, const char* tag) {
  sim_test::TempDir dir(tag);
  const SimConfig c = load_config("", sets);
  ScenarioRunOptions opt;
  opt.timing = false;
  opt.plan_at = {0.8};
  const ScenarioRunResult r = run_scenario(c, opt, dir.str());
  std::string all;
  for (const auto& f : r.files) all += f + "\n" + sim_test::read_file(dir.file(f));
  return all;
}

std::string margin_outputs(const std::vector<std::string>& sets) {
  const SimConfig c = load_config("", sets);
  std::string all;
  for (ControllerKind ctrl : {ControllerKind::Contingency, ControllerKind::Regular}) {
    const MarginJobResult r = run_margin_job(c, MarginJob{"paper", 7, cmpc::TailMode::Hold, MarginKind::Amplitude,
                                                          Axis::X, ctrl});
    char buf[128];
    std::snprintf(buf, sizeof buf, "%d %.17g %.17g %.17g|", r.result.runs, r.result.margin.value_or(-1.0),
                  r.result.first_fail.value_or(-1.0), r.result.first_fail_time);
    all += buf;
  }
  return all;
}

std::string config_error(const std::vector<std::string>& sets) {
  try {
    (void)load_config("", sets);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace

TEST(StartPolicy, NoneLeavesEveryOutputByteIdentical) {
  for (const char* scen : {"scenario.kind=random", "scenario.kind=sine"}) {
    const std::string plain = scenario_outputs({scen}, "start_plain");
    const std::string none = scenario_outputs({scen, "start.policy=none"}, "start_none");
    CHECK(plain.size() > 1000);
    CHECK_TRUE_TEXT(plain == none, scen);
  }
  const std::string wait = scenario_outputs({"scenario.kind=random", "start.policy=wait"}, "start_wait");
  CHECK_FALSE(wait == scenario_outputs({"scenario.kind=random"}, "start_plain2"));  // the comparison can fail
  const std::vector<std::string> coarse = {"margins.amplitude_step=0.05"};
  std::vector<std::string> coarse_none = coarse;
  coarse_none.push_back("start.policy=none");
  STRCMP_EQUAL(margin_outputs(coarse).c_str(), margin_outputs(coarse_none).c_str());
  STRCMP_EQUAL(to_toml(load_config("", {})).c_str(), to_toml(load_config("", {"start.policy=none"})).c_str());
  CHECK(to_toml(load_config("", {})).find("[start]") == std::string::npos);
  CHECK(to_toml(load_config("", {"start.policy=wait"})).find("[start]\npolicy = \"wait\"") != std::string::npos);
}

TEST(StartPolicy, WaitStartsAfterTheCertifiedWaitWithAFeasibleFirstTick) {
  const SimConfig none = load_config("", {"scenario.kind=random"});
  const SimConfig wait = load_config("", {"scenario.kind=random", "start.policy=wait"});
  AxisRunOptions opt;
  opt.timing = false;
  const AxisRunResult r0 = run_axis(none, ControllerKind::Contingency, Axis::X, opt);
  CHECK(!r0.ticks.empty());
  CHECK_FALSE(r0.ticks[0].closed_form_feasible);  // the stated T_init cannot carry +-0.5 m/s^2 on x
  const StartDecision d = decide_start(wait);
  CHECK_FALSE(d.refused);
  CHECK(d.wait_ticks > 0);
  CHECK(d.cert[0].wait.kind == cmpc::WaitKind::Wait);
  DOUBLES_EQUAL(none.gait.T_init + d.wait_ticks * none.dt(), d.T_init, 1e-12);
  const AxisRunResult r = run_axis(wait, ControllerKind::Contingency, Axis::X, opt);
  DOUBLES_EQUAL(d.wait, r.start_wait, 0.0);
  CHECK(!r.ticks.empty());
  CHECK(r.ticks[0].closed_form_feasible);
  CHECK(r.ticks[0].feasible);
  CHECK(r.fail_tick != 0);
  // The walk is longer by the wait: T_init + wait + 7 (T_ss + T_ds).
  LONGS_EQUAL(r0.ticks_run + d.wait_ticks, r.ticks_run);
  // Just one tick shorter does not certify: the wait is the shortest.
  SimConfig shorter = none;
  shorter.gait.T_init = d.T_init - none.dt();
  const AxisRunResult rs = run_axis(shorter, ControllerKind::Contingency, Axis::X, opt);
  CHECK_FALSE(rs.ticks[0].closed_form_feasible);
  CHECK(decide_start(wait).text.find("can start in") == 0);
}

TEST(StartPolicy, RefuseNeverStartsAnUncertifiedWalk) {
  const SimConfig refuse = load_config("", {"scenario.kind=random", "start.policy=refuse"});
  AxisRunOptions opt;
  opt.timing = false;
  for (ControllerKind ctrl : {ControllerKind::Contingency, ControllerKind::Regular}) {
    const AxisRunResult r = run_axis(refuse, ctrl, Axis::X, opt);
    CHECK(r.start_refused);
    CHECK(r.failed);
    LONGS_EQUAL(0, r.ticks_run);
    CHECK(r.ticks.empty());
  }
  const StartDecision d = decide_start(refuse);
  CHECK(d.refused);
  CHECK(d.text.find("cannot start: a_max 0.5 > 0.103 certifiable on x") == 0);
  // A certified start (the sine's +-0.04) starts as `none` does.
  const AxisRunResult a = run_axis(load_config("", {"scenario.kind=sine", "start.policy=refuse"}),
                                   ControllerKind::Contingency, Axis::X, opt);
  const AxisRunResult b = run_axis(load_config("", {"scenario.kind=sine"}), ControllerKind::Contingency, Axis::X, opt);
  CHECK_FALSE(a.start_refused);
  LONGS_EQUAL(b.ticks_run, a.ticks_run);
  DOUBLES_EQUAL(b.ticks.back().com, a.ticks.back().com, 0.0);
}

TEST(StartPolicy, AWaitBeyondMaxWaitIsRefused) {
  const SimConfig c = load_config("", {"scenario.kind=random", "start.policy=wait", "start.max_wait=0.02"});
  const StartDecision d = decide_start(c);
  CHECK(d.refused);
  CHECK(d.text.find("cannot start within max_wait") == 0);
  AxisRunOptions opt;
  CHECK(run_axis(c, ControllerKind::Contingency, Axis::X, opt).start_refused);
}

TEST(StartPolicy, BadValuesNameTheirKey) {
  STRCMP_CONTAINS("start.policy: unknown value \"later\"", config_error({"start.policy=later"}).c_str());
  STRCMP_CONTAINS("start.max_wait: must be >= 0", config_error({"start.max_wait=-1"}).c_str());
}
