// The sensitivity study (sensitivity.hpp): its baseline variant reproduces the Table II sweep's
// cells, its CSV reads back to the same values, and the margin scenario's start offset shifts the
// profile in time while the bounds stay known from t = 0.
#include <cmath>
#include <string>

#include "cmpc_sim/sensitivity.hpp"
#include "cmpc_sim/surface_motion.hpp"

#include "sim_test_support.hpp"  // last: CppUTest redefines new

using namespace cmpc::sim;
using cmpc::Axis;
using cmpc::InitRegion;
using cmpc::TailMode;

TEST_GROUP(Sensitivity) {
  void setup() override { sim_test::HostHeap::setup(); }
  void teardown() override { sim_test::HostHeap::teardown(); }
};

TEST(Sensitivity, MarginStartOffsetDelaysTheProfileOnly) {
  ScenarioConfig sc;
  sc.kind = ScenarioKind::Margin;
  sc.margin.axis = Axis::X;
  sc.margin.A = 0.005;
  sc.margin.f = 1.25;
  sc.margin.start = 0.15;
  const SurfaceMotion x(sc, Axis::X, 2.0);
  const double w = 2.0 * 3.14159265358979323846 * 1.25, amp = 0.005 * w * w;
  DOUBLES_EQUAL(0.0, x(0.0), 0.0);
  DOUBLES_EQUAL(0.0, x(0.149), 0.0);
  for (double t = 0.15; t < 1.3; t += 0.043) DOUBLES_EQUAL(-amp * std::sin(w * (t - 0.15)), x(t), 1e-14);
  DOUBLES_EQUAL(amp, x.default_a_max(), 1e-15);  // bounds do not depend on the offset
  DOUBLES_EQUAL(-amp, x.default_a_min(), 1e-15);
}

TEST(Sensitivity, BaselineVariantEqualsTheSweepAndTheCsvRoundTrips) {
  // A short horizon and coarse grids keep the suite fast under the sanitizers; the logic is the same.
  const SimConfig c = load_config("", {"horizon.N=20", "margins.amplitude_step=0.05", "margins.frequency_step=0.1"});
  SensitivityOptions o;
  o.t_init = {c.gait.T_init};
  o.offsets = {0.0};
  o.regions = {InitRegion::Hull};
  o.tails = {TailMode::Hold};
  const SensitivityRun run = run_sensitivity(c, o, nullptr);
  LONGS_EQUAL(8, static_cast<long>(run.cells.size()));
  for (const auto& cell : run.cells) {
    MarginJob job{"paper", c.margins.paper_steps, TailMode::Hold, cell.kind, cell.axis, cell.controller};
    const MarginJobResult ref = run_margin_job(c, job);
    CHECK(ref.result.margin == cell.result.margin);
    CHECK(ref.result.first_fail == cell.result.first_fail);
  }
  sim_test::TempDir dir("sensitivity");
  write_sensitivity_csv(dir.file("s.csv"), run);
  const SensitivityRun back = read_sensitivity_csv(dir.file("s.csv"), c.margins);
  LONGS_EQUAL(static_cast<long>(run.cells.size()), static_cast<long>(back.cells.size()));
  LONGS_EQUAL(run.runs, back.runs);
  for (std::size_t i = 0; i < run.cells.size(); ++i) {
    DOUBLES_EQUAL(run.cells[i].value(), back.cells[i].value(), 1e-12);
    CHECK(run.cells[i].kind == back.cells[i].kind);
    CHECK(run.cells[i].axis == back.cells[i].axis);
    CHECK(run.cells[i].controller == back.cells[i].controller);
  }
  const std::string md = sensitivity_markdown(back, c.gait.T_init, "s.png");
  CHECK(md.find("| amplitude x c1 | hold |") != std::string::npos);
  CHECK(md.find("![sensitivity](s.png)") != std::string::npos);
}

TEST(Sensitivity, MalformedCsvIsAnError) {
  const SimConfig c = load_config("", {});
  sim_test::TempDir dir("sensitivity_bad");
  {
    std::ofstream f(dir.file("bad.csv"));
    f << "T_init,init_region,tail,start_offset,kind,axis,controller,margin,first_fail,first_fail_time,runs\n"
      << "0.25,hull,sideways,0,amplitude,x,c1,0.1,0.11,0,11\n";
  }
  bool threw = false;
  try {
    (void)read_sensitivity_csv(dir.file("bad.csv"), c.margins);
  } catch (const std::runtime_error&) {
    threw = true;
  }
  CHECK(threw);
  {
    std::ofstream f(dir.file("empty.csv"));
    f << "T_init,init_region,tail,start_offset,kind,axis,controller,margin,first_fail,first_fail_time,runs\n";
  }
  threw = false;
  try {
    (void)read_sensitivity_csv(dir.file("empty.csv"), c.margins);
  } catch (const std::runtime_error&) {
    threw = true;
  }
  CHECK(threw);
}
