// The scenario profiles of contract section 9, against their definitions.
#include <cmath>

#include "cmpc_sim/splitmix64.hpp"
#include "cmpc_sim/surface_motion.hpp"

#include "sim_test_support.hpp"  // last: CppUTest redefines new

using namespace cmpc::sim;
using cmpc::Axis;

TEST_GROUP(ScenarioProfiles) {
  void setup() override { sim_test::HostHeap::setup(); }
  void teardown() override { sim_test::HostHeap::teardown(); }
};

TEST(ScenarioProfiles, SineIsZeroBeforeItsStartThenThePapersFormula) {
  ScenarioConfig sc;
  sc.kind = ScenarioKind::Sine;
  const SurfaceMotion x(sc, Axis::X, 2.0), y(sc, Axis::Y, 2.0);
  DOUBLES_EQUAL(0.0, x(0.39), 0.0);
  DOUBLES_EQUAL(0.0, y(0.0), 0.0);
  for (double t = 0.4; t < 1.3; t += 0.037) {
    DOUBLES_EQUAL(-0.04 * std::sin(6.28 * (t - 0.4)), x(t), 1e-15);
    DOUBLES_EQUAL(-0.22 * std::sin(10.47 * (t - 0.4)), y(t), 1e-15);
  }
  DOUBLES_EQUAL(-0.04, x.default_a_min(), 0.0);
  DOUBLES_EQUAL(0.22, y.default_a_max(), 0.0);
}

TEST(ScenarioProfiles, RandomKnotsComeFromSplitMix64SeedForXAndSeedPlusOneForY) {
  ScenarioConfig sc;
  sc.kind = ScenarioKind::Random;
  sc.random.seed = 7;
  const SurfaceMotion x(sc, Axis::X, 2.0), y(sc, Axis::Y, 2.0);
  SplitMix64 gx(7), gy(8);
  DOUBLES_EQUAL(0.0, x(0.3), 0.0);
  DOUBLES_EQUAL(0.0, x(0.1), 0.0);
  for (int j = 1; j < 10; ++j) {
    const double t = 0.3 + 0.1 * j;
    const double kx = -0.5 + 1.0 * gx.uniform(), ky = -0.75 + 1.5 * gy.uniform();
    DOUBLES_EQUAL(kx, x.knots()[static_cast<std::size_t>(j)], 0.0);
    DOUBLES_EQUAL(kx, x(t), 1e-12);
    DOUBLES_EQUAL(ky, y(t), 1e-12);
  }
  // Piecewise linear between knots.
  const double mid = 0.5 * (x.knots()[2] + x.knots()[3]);
  DOUBLES_EQUAL(mid, x(0.55), 1e-12);
  DOUBLES_EQUAL(-0.5, x.default_a_min(), 0.0);
  DOUBLES_EQUAL(0.75, y.default_a_max(), 0.0);
}

TEST(ScenarioProfiles, MarginMovesOneAxisFromTimeZeroWithBoundsAOmegaSquared) {
  ScenarioConfig sc;
  sc.kind = ScenarioKind::Margin;
  sc.margin.axis = Axis::Y;
  sc.margin.A = 0.005;
  sc.margin.f = 1.25;
  const SurfaceMotion x(sc, Axis::X, 2.0), y(sc, Axis::Y, 2.0);
  const double w = 2.0 * M_PI * 1.25;
  for (double t = 0.0; t < 1.3; t += 0.05) {
    DOUBLES_EQUAL(0.0, x(t), 0.0);
    DOUBLES_EQUAL(-0.005 * w * w * std::sin(w * t), y(t), 1e-14);
  }
  DOUBLES_EQUAL(0.005 * w * w, y.default_a_max(), 1e-14);
  DOUBLES_EQUAL(0.0, x.default_a_max(), 0.0);
}
