// `cmpc-sim report` on a small configuration (short horizon, coarse grids, no figures): report.md
// holds the paper's Table II beside the reproduction, the t = 0 limit from initial_limit.csv's
// values, the claims, and the sensitivity study when its CSV is there; every output is complete.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "cmpc_sim/margins.hpp"
#include "cmpc_sim/report.hpp"

#include "sim_test_support.hpp"  // last: CppUTest redefines new

using namespace cmpc::sim;

TEST_GROUP(Report) {
  void setup() override { sim_test::HostHeap::setup(); }
  void teardown() override { sim_test::HostHeap::teardown(); }
};

namespace {
std::string slurp(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}
bool has(const std::string& text, const std::string& what) { return text.find(what) != std::string::npos; }
}  // namespace

TEST(Report, PaperBesideReproductionLimitClaimsAndSensitivity) {
  const SimConfig c = load_config("", {"horizon.N=20", "map.f_count=2", "map.acc_count=2", "margins.amplitude_step=0.1",
                                       "margins.frequency_step=0.5"});
  sim_test::TempDir dir("report");
  SensitivityOptions so;
  so.t_init = {0.5};
  so.offsets = {0.1};
  so.regions = {cmpc::InitRegion::Hull};
  so.tails = {cmpc::TailMode::Hold};
  ReportOptions sens;
  sens.out_dir = dir.file("sensitivity");
  sens.plots = false;
  LONGS_EQUAL(0, write_sensitivity(c, so, sens, nullptr));

  ReportOptions o;
  o.out_dir = dir.str();
  o.plots = false;
  o.command_line = "cmpc-sim report (test)";
  LONGS_EQUAL(0, write_report(c, o, nullptr));
  const std::string md = slurp(dir.file("report.md"));
  CHECK(has(md, "## Table II: the paper beside the reproduction"));
  CHECK(has(md, "| amplitude (m/s^2) x C1 | 0.15 |"));  // the paper's value, quoted
  CHECK(has(md, "## The t = 0 feasibility limit of C1"));
  const InitialLimit x = initial_amplitude_limit(c, cmpc::Axis::X, cmpc::TailMode::Hold);
  CHECK(x.limit.has_value());
  char limit[32];
  std::snprintf(limit, sizeof limit, "%.6f", *x.limit);
  CHECK(has(md, limit));  // the computed value, not a typed one
  CHECK(has(md, "## The paper's qualitative claims, one by one"));
  // The certified start (contract section 11): Table II's two columns, the section, the re-checked claims.
  CHECK(has(md, "| paper / hold, certified start | paper / truncated, certified start |"));
  CHECK(has(md, "## The certified start (contract section 11)"));
  CHECK(has(md, "**The paper's claims re-checked with the certified start.**"));
  CHECK(std::filesystem::exists(dir.file("start_certificate.csv")));
  CHECK(has(md, "(same configuration as this report)"));
  CHECK(has(md, "| amplitude x c1 | hold |"));
  CHECK(std::filesystem::exists(dir.file("initial_limit.csv")));
  CHECK(!std::filesystem::exists(dir.file("report.md.tmp")));
  CHECK(has(slurp(dir.file("initial_limit.csv")), "axis,tail,controller,limit"));
}

TEST(Report, MissingSensitivityIsSaidNotInvented) {
  const SimConfig c = load_config("", {"horizon.N=20", "map.f_count=2", "map.acc_count=2", "margins.amplitude_step=0.1",
                                       "margins.frequency_step=0.5"});
  sim_test::TempDir dir("report_nosens");
  ReportOptions o;
  o.out_dir = dir.str();
  o.plots = false;
  LONGS_EQUAL(0, write_report(c, o, nullptr));
  const std::string md = slurp(dir.file("report.md"));
  CHECK(has(md, "**Not included in this report**"));
  CHECK(has(md, "scripts/run_sensitivity.sh"));
}
