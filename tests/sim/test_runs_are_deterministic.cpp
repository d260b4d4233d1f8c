// The same configuration gives byte-identical outputs on every run when timing is off: the CSVs of
// two runs of the random scenario (fallback ticks included) and of the sine scenario with plans.
#include "cmpc_sim/scenario_runner.hpp"

#include "sim_test_support.hpp"  // last: CppUTest redefines new

using namespace cmpc::sim;

namespace {
void check_identical_runs(const std::vector<std::string>& sets, const std::vector<double>& plan_at) {
  sim_test::TempDir a("det_a"), b("det_b");
  const SimConfig c = load_config("", sets);
  ScenarioRunOptions opt;
  opt.timing = false;
  opt.plan_at = plan_at;
  const ScenarioRunResult ra = run_scenario(c, opt, a.str());
  const ScenarioRunResult rb = run_scenario(c, opt, b.str());
  CHECK(!ra.files.empty());
  LONGS_EQUAL(static_cast<long>(ra.files.size()), static_cast<long>(rb.files.size()));
  for (std::size_t i = 0; i < ra.files.size(); ++i) {
    STRCMP_EQUAL(ra.files[i].c_str(), rb.files[i].c_str());
    const std::string fa = sim_test::read_file(a.file(ra.files[i]));
    const std::string fb = sim_test::read_file(b.file(rb.files[i]));
    CHECK(fa.size() > 100);
    CHECK_TRUE_TEXT(fa == fb, ra.files[i].c_str());
  }
}
}  // namespace

TEST_GROUP(RunsAreDeterministic) {
  void setup() override { sim_test::HostHeap::setup(); }
  void teardown() override { sim_test::HostHeap::teardown(); }
};

TEST(RunsAreDeterministic, RandomScenarioBothControllersIdenticalCsvs) {
  check_identical_runs({"scenario.kind=random"}, {0.8});
}

TEST(RunsAreDeterministic, SineScenarioWithPlansIdenticalCsvs) {
  check_identical_runs({"scenario.kind=sine", "horizon.tail=truncated"}, {1.02});
}

TEST(RunsAreDeterministic, TheCsvHasTheContractColumnsFirst) {
  sim_test::TempDir a("det_cols");
  ScenarioRunOptions opt;
  opt.timing = false;
  const ScenarioRunResult r = run_scenario(load_config("", {"scenario.kind=sine", "controller.kind=c1"}), opt, a.str());
  const std::string text = sim_test::read_file(a.file("sine_c1_x.csv"));
  const std::string header = text.substr(0, text.find('\n'));
  CHECK_EQUAL(0u, header.find("t,axis,controller,zmp,com,com_vel,dcm,surface_acc,feasible,iterations,solve_us"));
  LONGS_EQUAL(2, static_cast<long>(r.files.size()));
}
