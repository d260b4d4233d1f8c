// The plant (contract section 7) against the LIP's closed-form solutions.
//
// xdd = w^2 (x - z) - a(t). With z and a constant the equilibrium is p = z + a / w^2 (xdd = 0 there),
// so x(t) = p + (x0 - p) cosh(w t) + (v0 / w) sinh(w t).
// With a(t) = c t (a ramp, which tests that a is read at every RK4 stage's own time) the particular
// solution is z + c t / w^2, so x(t) = z + c t / w^2 + (x0 - z) cosh(w t) + ((v0 - c / w^2) / w) sinh(w t).
#include <cmath>

#include "cmpc_sim/lip_plant.hpp"

#include "sim_test_support.hpp"  // last: CppUTest redefines new

using cmpc::sim::integrate_tick;
using cmpc::sim::PlantState;

namespace {
const double kOmega = std::sqrt(9.81 / 0.26);
constexpr double kDt = 0.01;
constexpr int kSubsteps = 10;
}  // namespace

TEST_GROUP(PlantMatchesLipSolution){};

TEST(PlantMatchesLipSolution, ConstantZmpAndConstantAccelerationFollowCoshSinh) {
  const double z = 0.013, a = 0.21, x0 = 0.02, v0 = -0.015;
  const double p = z + a / (kOmega * kOmega);
  PlantState s{x0, v0};
  for (int k = 0; k < 100; ++k) {
    s = integrate_tick(s, z, k * kDt, kDt, kSubsteps, kOmega, [a](double) { return a; });
    const double t = (k + 1) * kDt;
    const double x = p + (x0 - p) * std::cosh(kOmega * t) + v0 / kOmega * std::sinh(kOmega * t);
    const double v = (x0 - p) * kOmega * std::sinh(kOmega * t) + v0 * std::cosh(kOmega * t);
    DOUBLES_EQUAL(x, s.com, 1e-9);
    DOUBLES_EQUAL(v, s.com_vel, 1e-9 * kOmega);
  }
}

TEST(PlantMatchesLipSolution, RampAccelerationIsEvaluatedAtEachStageTime) {
  const double z = -0.004, c = 0.8, x0 = 0.001, v0 = 0.03;
  const double w2 = kOmega * kOmega;
  PlantState s{x0, v0};
  for (int k = 0; k < 100; ++k) {
    s = integrate_tick(s, z, k * kDt, kDt, kSubsteps, kOmega, [c](double t) { return c * t; });
    const double t = (k + 1) * kDt;
    const double x = z + c * t / w2 + (x0 - z) * std::cosh(kOmega * t) + (v0 - c / w2) / kOmega * std::sinh(kOmega * t);
    DOUBLES_EQUAL(x, s.com, 1e-9);
  }
}

TEST(PlantMatchesLipSolution, AtTheEquilibriumTheComStaysPut) {
  // x0 = z + a / w^2, v0 = 0: the surface's push is balanced by the ZMP offset for ever.
  const double z = 0.05, a = -0.3;
  const double p = z + a / (kOmega * kOmega);
  PlantState s{p, 0.0};
  for (int k = 0; k < 130; ++k) s = integrate_tick(s, z, k * kDt, kDt, kSubsteps, kOmega, [a](double) { return a; });
  DOUBLES_EQUAL(p, s.com, 1e-12);
  DOUBLES_EQUAL(0.0, s.com_vel, 1e-12);
}
