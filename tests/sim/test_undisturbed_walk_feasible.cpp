// On a still surface (a = 0, bounds [0, 0], tail hold) both controllers walk the paper's seven
// steps with a feasible QP at every tick, on both axes, at every supported horizon; the solver and
// the closed-form feasibility agree at every tick.
#include <cmath>

#include "cmpc_sim/closed_loop.hpp"

#include "sim_test_support.hpp"  // last: CppUTest redefines new

using namespace cmpc::sim;
using cmpc::Axis;

namespace {
SimConfig still_surface(int N) {
  SimConfig c = load_config("", {"scenario.kind=none", "horizon.tail=hold", "x.a_min=0", "x.a_max=0", "y.a_min=0",
                                 "y.a_max=0", "horizon.N=" + std::to_string(N)});
  return c;
}

void check_walk(const SimConfig& c, ControllerKind id, Axis axis) {
  AxisRunOptions opt;
  opt.timing = false;
  const AxisRunResult r = run_axis(c, id, axis, opt);
  LONGS_EQUAL(std::lround(c.run_duration() / c.dt()), static_cast<long>(r.ticks.size()));
  CHECK_FALSE(r.failed);
  LONGS_EQUAL(0, r.fallback_ticks);
  LONGS_EQUAL(0, r.solver_disagreements);
  for (const TickRecord& t : r.ticks) {
    CHECK(t.feasible);
    CHECK(t.closed_form_feasible);
    CHECK(t.zmp >= t.region_lo - 1e-12 && t.zmp <= t.region_hi + 1e-12);
    CHECK(t.kkt < 1e-7);
  }
  // It walks: the COM ends near the plan's forward progress in x, between the feet in y.
  if (axis == Axis::X) CHECK(r.ticks.back().com > 0.25);
  if (axis == Axis::Y) CHECK(std::fabs(r.ticks.back().com) < 0.05);
}
}  // namespace

TEST_GROUP(UndisturbedWalkFeasible) {
  void setup() override { sim_test::HostHeap::setup(); }
  void teardown() override { sim_test::HostHeap::teardown(); }
};

TEST(UndisturbedWalkFeasible, C1BothAxesPaperHorizon) {
  const SimConfig c = still_surface(100);
  check_walk(c, ControllerKind::Contingency, Axis::X);
  check_walk(c, ControllerKind::Contingency, Axis::Y);
}

TEST(UndisturbedWalkFeasible, C2BothAxesPaperHorizon) {
  const SimConfig c = still_surface(100);
  check_walk(c, ControllerKind::Regular, Axis::X);
  check_walk(c, ControllerKind::Regular, Axis::Y);
}

TEST(UndisturbedWalkFeasible, EverySupportedHorizonAndCouplingLength) {
  for (int N : kSupportedHorizons) {
    SimConfig c = still_surface(N);
    for (int n = 1; n <= kMaxCoupled; ++n) {
      c.n = n;
      for (Axis a : {Axis::X, Axis::Y}) check_walk(c, ControllerKind::Contingency, a);
    }
    for (Axis a : {Axis::X, Axis::Y}) check_walk(c, ControllerKind::Regular, a);
  }
}
