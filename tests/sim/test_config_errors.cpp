// Configuration errors: each class (unknown key, wrong type, out of range, unsupported N) is a
// ConfigError that names the key; a valid file round-trips through to_toml().
#include <string>

#include "cmpc_sim/sim_config.hpp"

#include "sim_test_support.hpp"  // last: CppUTest redefines new

using namespace cmpc::sim;

namespace {
// The error of loading `toml` (as a file) with `sets`, or "" when it loads.
ConfigError load_error(const std::string& toml, const std::vector<std::string>& sets = {}) {
  sim_test::TempDir dir("config");
  const std::string path = dir.file("c.toml");
  sim_test::write_file(path, toml);
  try {
    (void)load_config(path, sets);
  } catch (const ConfigError& e) {
    return e;
  }
  return ConfigError("", "no error");
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }
}  // namespace

TEST_GROUP(ConfigErrors) {
  void setup() override { sim_test::HostHeap::setup(); }
  void teardown() override { sim_test::HostHeap::teardown(); }
};

TEST(ConfigErrors, UnknownKeyIsNamedWithItsLine) {
  const ConfigError e = load_error("[horizon]\nN = 100\nNN = 3\n");
  STRCMP_EQUAL("horizon.NN", e.key().c_str());
  CHECK(contains(e.what(), "unknown key"));
  CHECK(contains(e.what(), "c.toml:3"));
}

TEST(ConfigErrors, UnknownSectionIsNamed) {
  const ConfigError e = load_error("[horizn]\nN = 100\n");
  STRCMP_EQUAL("horizn", e.key().c_str());
  CHECK(contains(e.what(), "unknown section"));
}

TEST(ConfigErrors, WrongTypeSaysWhatWasExpected) {
  const ConfigError e = load_error("[horizon]\nN = \"hundred\"\n");
  STRCMP_EQUAL("horizon.N", e.key().c_str());
  CHECK(contains(e.what(), "expected an integer, got string \"hundred\""));
  const ConfigError f = load_error("[model]\nl = true\n");
  STRCMP_EQUAL("model.l", f.key().c_str());
  CHECK(contains(f.what(), "expected a number"));
  const ConfigError g = load_error("[horizon]\ntail = 3\n");
  CHECK(contains(g.what(), "expected a string (one of hold, truncated)"));
}

TEST(ConfigErrors, OutOfRangeValuesAreNamed) {
  const ConfigError e = load_error("[model]\nl = -0.26\n");
  STRCMP_EQUAL("model.l", e.key().c_str());
  CHECK(contains(e.what(), "must be > 0, got -0.26"));
  STRCMP_EQUAL("x.j_max", load_error("[x]\nj_max = -1\n").key().c_str());
  STRCMP_EQUAL("gait.steps", load_error("[gait]\nsteps = 0\n").key().c_str());
  STRCMP_EQUAL("horizon.tail", load_error("[horizon]\ntail = \"forever\"\n").key().c_str());
  // Cross-field rules blame one key.
  STRCMP_EQUAL("x.a_min", load_error("[x]\na_min = 0.5\na_max = 0.1\n").key().c_str());
  STRCMP_EQUAL("map.f_min", load_error("", {"map.f_min=5"}).key().c_str());
}

TEST(ConfigErrors, UnsupportedHorizonListsTheSupportedOnes) {
  const ConfigError e = load_error("[horizon]\nN = 37\n");
  STRCMP_EQUAL("horizon.N", e.key().c_str());
  CHECK(contains(e.what(), "unsupported horizon"));
  CHECK(contains(e.what(), "20, 50, 100, 200"));
  const ConfigError n = load_error("", {"horizon.n=4"});
  STRCMP_EQUAL("horizon.n", n.key().c_str());
  CHECK(contains(n.what(), "1..3"));
}

TEST(ConfigErrors, SetOverridesTheFileAndParsesBareStrings) {
  sim_test::TempDir dir("config_set");
  const std::string path = dir.file("c.toml");
  sim_test::write_file(path, "[horizon]\nN = 100\ntail = \"hold\"\n");
  const SimConfig c = load_config(path, {"horizon.N=50", "horizon.tail=truncated", "scenario.kind=random", "x.a_max=0.3"});
  LONGS_EQUAL(50, c.N);
  CHECK(c.tail == cmpc::TailMode::Truncated);
  CHECK(c.scenario.kind == ScenarioKind::Random);
  CHECK(c.x.a_max.has_value());
  DOUBLES_EQUAL(0.3, *c.x.a_max, 0.0);
  CHECK_FALSE(c.x.a_min.has_value());  // still the scenario's
  STRCMP_EQUAL("horizon.M", load_error("", {"horizon.M=1"}).key().c_str());
  STRCMP_EQUAL("horizonN", load_error("", {"horizonN=1"}).key().c_str());
}

TEST(ConfigErrors, EffectiveConfigRoundTripsThroughToToml) {
  sim_test::TempDir dir("config_roundtrip");
  const SimConfig a = load_config("", {"horizon.N=200", "gait.steps=20", "scenario.A=0.0125", "y.a_min=-0.1"});
  const std::string text = to_toml(a);
  sim_test::write_file(dir.file("rt.toml"), text);
  const SimConfig b = load_config(dir.file("rt.toml"), {});
  STRCMP_EQUAL(text.c_str(), to_toml(b).c_str());
  LONGS_EQUAL(200, b.N);
  DOUBLES_EQUAL(-0.1, *b.y.a_min, 0.0);
}

TEST(ConfigErrors, ThePaperConfigLoadsAndIsTheBuiltInDefault) {
  const std::string paper = std::string(CMPC_SOURCE_DIR) + "/config/paper.toml";
  const SimConfig c = load_config(paper, {});
  STRCMP_EQUAL(to_toml(SimConfig{}).c_str(), to_toml(c).c_str());
}
