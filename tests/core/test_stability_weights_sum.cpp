// Stability-constraint weights (contract section 4): every A_i > 0, sum A_i = 1 - e^{-omega T_c}
// with the truncated tail and exactly 1 with the hold tail (the property that makes the hold
// constraint translation invariant), each A_i equal to omega * int of e^{-omega tau} over slice i.
//
// Tolerances (sums are of numbers near 1, so absolute): double 1e-14 on the sum and 1e-13
// relative per weight; float 5e-6 on the sum and 2e-5 relative per weight (the weights come from a
// running product, whose rounding grows with i: up to 200 products here; the largest float errors
// seen are 1.5e-6 and 6.4e-6).
#include <cmath>
#include <initializer_list>

#include "cmpc/mpc_formulation.hpp"
#include "cmpc/stability_constraint.hpp"
#include "test_support.hpp"

#include <CppUTest/TestHarness.h>

namespace {

using ld = long double;
using cmpc::TailMode;

constexpr int kCapacity = 200;

template <typename T>
void check_weights(T omega, T dt, int horizon, double sum_tol, double weight_tol) {
  using Vec = Eigen::Matrix<T, kCapacity, 1>;
  for (TailMode tail : {TailMode::Truncated, TailMode::Hold}) {
    Vec A = Vec::Constant(T(-7));  // garbage that must be overwritten, padding included
    cmpc::stability_weights<T, kCapacity>(omega, dt, horizon, tail, A);
    const ld w = ld(omega), h = ld(dt);
    ld sum = 0;
    for (int i = 0; i < horizon; ++i) {
      CHECK(A(i) > T(0));
      // omega * int_{i dt}^{(i+1) dt} e^{-omega tau} dtau, in long double
      ld expected = std::exp(-w * h * ld(i)) * -std::expm1(-w * h);
      if (tail == TailMode::Hold && i == horizon - 1) expected += std::exp(-w * h * ld(horizon));
      CHECK(std::fabs(ld(A(i)) - expected) <= ld(weight_tol) * expected);
      sum += ld(A(i));
    }
    for (int i = horizon; i < kCapacity; ++i) CHECK(A(i) == T(0));
    const ld expected_sum = tail == TailMode::Hold ? 1.0L : -std::expm1(-w * h * ld(horizon));
    CHECK(std::fabs(sum - expected_sum) <= ld(sum_tol));
  }
}

template <typename T>
void check_weight_grid(double sum_tol, double weight_tol) {
  for (int horizon : {1, 2, 3, 10, 50, 100, 137, 200}) {
    for (double omega : {0.5, 3.0, 6.142536, 12.0, 30.0}) {
      for (double horizon_time : {0.05, 0.3, 1.0, 3.0}) {
        check_weights<T>(T(omega), T(horizon_time) / T(horizon), horizon, sum_tol, weight_tol);
      }
    }
  }
}

}  // namespace

TEST_GROUP(StabilityWeights){};

TEST(StabilityWeights, PositiveAndSumToTheTailsTotalDouble) { check_weight_grid<double>(1e-14, 1e-13); }
TEST(StabilityWeights, PositiveAndSumToTheTailsTotalFloat) { check_weight_grid<float>(5e-6, 2e-5); }

// The paper's numbers: omega = sqrt(9.81 / 0.26) = 6.1425, dt = 0.01, so the truncated constraint
// misses e^{-6.1425} = 0.2 % of the weight (contract section 4).
TEST(StabilityWeights, PaperHorizonMissesTwoPerMilleWhenTruncated) {
  for (TailMode tail : {TailMode::Truncated, TailMode::Hold}) {
    cmpc::ContingencyMpc<double, 100, 1> c1;
    CHECK(c1.configure(cmpc_test::paper_params_x<double>(tail), cmpc::GaitParams<double>{},
                       cmpc::Axis::X) == cmpc::Status::Ok);
    DOUBLES_EQUAL(6.1425, c1.omega(), 5e-5);
    DOUBLES_EQUAL(0.01, c1.dt(), 1e-17);
    const double sum = c1.stability_weights_vector().sum();
    if (tail == TailMode::Hold) {
      DOUBLES_EQUAL(1.0, sum, 1e-14);
    } else {
      DOUBLES_EQUAL(1.0 - std::exp(-c1.omega()), sum, 1e-14);
      DOUBLES_EQUAL(0.00215, 1.0 - sum, 1e-5);
    }
    // The assembled QP carries exactly these weights.
    cmpc::CondensedQp<double, 100> qp;
    cmpc::TickTerms<double> terms;
    CHECK(c1.assemble(0, cmpc::AxisMeasurement<double>{}, 0.0, qp, terms) == cmpc::Status::Ok);
    CHECK(qp.A == c1.stability_weights_vector());
  }
}
