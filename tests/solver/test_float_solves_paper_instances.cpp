// The float instantiation (the firmware's) on the paper's sine runs, both axes, C1, N = 100: every
// tick's QP, rounded to float, solves Optimal, and its plan is within 5e-5 m (0.05 mm; float's
// epsilon is 6e-8 and the plans are ~0.1 m, the problem's conditioning costs the rest) of the
// double solution of the same QP. The float point's own KKT residual is below 1e-4 (scaled).
#include <memory>

#include "cmpc_qp/sine_run.hpp"
#include "solver_test_support.hpp"

// Last: CppUTest redefines `new` for its leak detector.
#include <CppUTest/TestHarness.h>

using namespace solver_test;

TEST_GROUP(FloatSolver){};

TEST(FloatSolver, PaperSineRunsMatchDoubleWithinFiftyMicrometres) {
  constexpr int kN = 100;
  for (cmpc::Axis axis : {cmpc::Axis::X, cmpc::Axis::Y}) {
    auto ctrl = std::make_unique<cmpc::ContingencyAxisController<double, kN>>();
    auto fsolver = std::make_unique<cmpc::DualActiveSetSolver<float, kN>>();
    auto dsolver = std::make_unique<cmpc::DualActiveSetSolver<double, kN>>();
    auto fqp = std::make_unique<CondensedQp<float, kN>>();
    auto dqp = std::make_unique<CondensedQp<double, kN>>();
    double worst = 0.0, worst_kkt = 0.0;
    int solved = 0;
    bool warm = false;
    const bool ran = cmpc::qpio::run_sine<kN>(
        cmpc::qpio::paper_sine(axis), *ctrl,
        [&](const cmpc::qpio::SineTick&, const CondensedQp<double, kN>& qp, const cmpc::AxisTickOutput<double>&) {
          std::string err;
          CHECK_TRUE(cmpc::qpio::to_condensed(cmpc::qpio::describe(qp), *fqp, &err));
          // The double reference solves the float-rounded data, so only the arithmetic differs.
          CHECK_TRUE(cmpc::qpio::to_condensed(cmpc::qpio::describe(*fqp), *dqp, &err));
          const SolveResult<float> rf = fsolver->solve(*fqp, warm ? WarmStart::Shifted : WarmStart::Cold);
          const SolveResult<double> rd = dsolver->solve(*dqp, WarmStart::Cold);
          STRCMP_EQUAL(to_string(SolveStatus::Optimal), to_string(rd.status));
          STRCMP_EQUAL(to_string(SolveStatus::Optimal), to_string(rf.status));
          warm = !qp.soft;
          const auto pf = point_of(*fsolver, *fqp);
          const auto pd = point_of(*dsolver, *dqp);
          worst = std::fmax(worst, inf_dist(pf.z, pd.z));
          const cmpc_ref::DenseQp dense = dense_expansion(*dqp);
          const Kkt k = dense_kkt(dense, pf.z, pf.lambda, pf.mu);
          worst_kkt = std::fmax(worst_kkt, k.max() / gradient_scale(dense, pf.z));
          ++solved;
        });
    CHECK_TRUE(ran);
    CHECK_EQUAL(130, solved);
    std::printf("\nfloat sine %s: max |z_float - z_double| %.3g m, max scaled KKT %.3g\n",
                axis == cmpc::Axis::X ? "x" : "y", worst, worst_kkt);
    CHECK_TRUE(worst <= 5e-5);
    CHECK_TRUE(worst_kkt <= 1e-4);
  }
}
