// The float controller (the firmware's instantiation) with its defaults, on the paper's runs.
//  * One source of defaults: AxisControllerT::configure with its default settings and a bare
//    DualActiveSetSolver use default_feasibility_tol<T>() (float 5e-6, double 1e-11).
//  * The states of `cmpc-sim run` (double C1, N = 100, sine and random, both axes) replayed through
//    ContingencyAxisController<float, 100>: no tick ends in a solver failure or a centre hold; on
//    every tick whose closed-form feasibility margin (double) is beyond 1e-5 m of DCM, float takes
//    the same branch (hard QP or fallback) as double; the hard-solved ZMP is within 1e-5 m of
//    double's (sine; random: also the fallback ZMP). Near-boundary ticks (|margin| <= 1e-3 m) are
//    counted and printed; the random runs cross the boundary, so they are included.
// Why 1e-5 m of margin: float resolves ~6e-8 relative on DCM terms of ~0.1 m, and the closed form
// sums 100 weighted bounds, so a verdict within a few 1e-6 m of the boundary may go either way.
#include <memory>
#include <string>

#include "cmpc_sim/closed_loop.hpp"
#include "cmpc_sim/sim_config.hpp"
#include "solver_test_support.hpp"

// Last: CppUTest redefines `new` for its leak detector.
#include <CppUTest/TestHarness.h>
#include <CppUTest/MemoryLeakWarningPlugin.h>

TEST_GROUP(FloatController) {
  void setup() override { MemoryLeakWarningPlugin::saveAndDisableNewDeleteOverloads(); }
  void teardown() override { MemoryLeakWarningPlugin::restoreNewDeleteOverloads(); }
};

TEST(FloatController, ConfigureAndBareSolverShareOneDefaultPerScalarType) {
  auto f = std::make_unique<cmpc::ContingencyAxisController<float, 100>>();
  auto d = std::make_unique<cmpc::ContingencyAxisController<double, 100>>();
  CHECK_TRUE(f->configure(cmpc::AxisControllerParams<float>{}, cmpc::GaitParams<float>{}, cmpc::Axis::X) == cmpc::Status::Ok);
  CHECK_TRUE(d->configure(cmpc::AxisControllerParams<double>{}, cmpc::GaitParams<double>{}, cmpc::Axis::X) == cmpc::Status::Ok);
  auto bf = std::make_unique<cmpc::DualActiveSetSolver<float, 100>>();
  auto bd = std::make_unique<cmpc::DualActiveSetSolver<double, 100>>();
  CHECK_EQUAL(cmpc::default_feasibility_tol<float>(), f->solver().settings().feasibility_tol);
  CHECK_EQUAL(cmpc::default_feasibility_tol<float>(), bf->settings().feasibility_tol);
  CHECK_EQUAL(cmpc::default_feasibility_tol<double>(), d->solver().settings().feasibility_tol);
  CHECK_EQUAL(cmpc::default_feasibility_tol<double>(), bd->settings().feasibility_tol);
  // Float cannot resolve double's tolerance on plans of ~0.1 m: the defaults must differ.
  CHECK_TRUE(static_cast<double>(cmpc::default_feasibility_tol<float>()) >
             100.0 * 0.1 * std::numeric_limits<float>::epsilon());
}

TEST(FloatController, PaperRunsReplayedInFloatMatchDouble) {
  for (const char* scenario : {"sine", "random"})
    for (cmpc::Axis axis : {cmpc::Axis::X, cmpc::Axis::Y}) {
      const cmpc::sim::SimConfig cfg = cmpc::sim::load_config(std::string(CMPC_SOURCE_DIR) + "/config/paper.toml",
                                                              {std::string("scenario.kind=") + scenario});
      cmpc::sim::AxisRunOptions opt;
      opt.timing = false;
      const cmpc::sim::AxisRunResult run = cmpc::sim::run_axis(cfg, cmpc::sim::ControllerKind::Contingency, axis, opt);
      CHECK_TRUE(!run.ticks.empty());
      cmpc::AxisControllerParams<float> p;
      p.horizon_time = 1.0f;
      p.tail = cmpc::TailMode::Hold;
      p.w_prev = 0.0f;
      p.bounds.a_min = static_cast<float>(run.bounds.a_min);
      p.bounds.a_max = static_cast<float>(run.bounds.a_max);
      p.bounds.j_min = static_cast<float>(run.bounds.j_min);
      p.bounds.j_max = static_cast<float>(run.bounds.j_max);
      auto ctrl = std::make_unique<cmpc::ContingencyAxisController<float, 100>>();
      CHECK_TRUE(ctrl->configure(p, cmpc::GaitParams<float>{}, axis) == cmpc::Status::Ok);
      double worst = 0.0;
      int near = 0, differ = 0, k = 0;
      for (const cmpc::sim::TickRecord& t : run.ticks) {
        const cmpc::AxisMeasurement<float> m{static_cast<float>(t.com), static_cast<float>(t.com_vel),
                                             static_cast<float>(t.surface_acc)};
        cmpc::AxisTickOutput<float> out;
        const std::string what = std::string(scenario) + " " + cmpc::sim::axis_name(axis) + " tick " + std::to_string(k);
        CHECK_TEXT(ctrl->tick(k, m, out) == cmpc::Status::Ok, what.c_str());
        CHECK_TEXT(out.outcome == cmpc::TickOutcome::HardSolved || out.outcome == cmpc::TickOutcome::InfeasibleFallback,
                   (what + ": " + cmpc::to_string(out.outcome)).c_str());
        const bool near_boundary = std::fabs(t.feasibility_margin) <= 1e-3;
        near += near_boundary ? 1 : 0;
        if (std::fabs(t.feasibility_margin) > 1e-5) {
          CHECK_EQUAL_TEXT(t.feasible, out.feasible(), (what + ": branch differs from double").c_str());
          if (t.feasible == out.feasible()) worst = std::fmax(worst, std::fabs(static_cast<double>(out.zmp) - t.zmp));
        } else {
          differ += t.feasible != out.feasible() ? 1 : 0;
        }
        ++k;
      }
      std::printf("\nfloat C1 %s %s: %d ticks, %d near the boundary (|margin| <= 1e-3 m), %d within 1e-5 m taking the "
                  "other branch, max |zmp_float - zmp_double| %.3g m",
                  scenario, cmpc::sim::axis_name(axis), k, near, differ, worst);
      CHECK_TRUE(worst <= 1e-5);
    }
}
