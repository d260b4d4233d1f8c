// The closed-form b of the stability constraint (contract sections 3-4) against numerical
// quadrature of the contract's envelope definition, and the envelope's own promises: it contains
// a_k at tau = 0 even when a_k is outside its bounds, and such a measurement is reported.
//
// Tolerance: |b - q| <= tol * max(|q|, scale), scale = max(|a_k|, |a_min|, |a_max|) / omega^2, the
// size of b for an envelope that sits at its largest value for ever (every envelope value lies
// within +-max(|a_k|, |a_min|, |a_max|)). tol = 1e-12 in double, 1e-6 in float (8 ulp; the largest seen is 2.1e-7, in double 4e-16).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include "cmpc/disturbance_envelope.hpp"
#include "cmpc/mpc_formulation.hpp"
#include "test_support.hpp"

#include <CppUTest/TestHarness.h>

namespace {

using ld = long double;
using cmpc::Branch;
using cmpc::TailMode;

// Gauss-Legendre rule on [-1, 1], nodes by Newton's method on P_n in long double. Exact for
// polynomials of degree 31; on panels where omega * width <= 0.5 the exponential's Taylor tail
// leaves an error near 0.5^32 / 32!, far below long double's rounding.
class GaussLegendre {
 public:
  static constexpr int kPoints = 16;
  GaussLegendre() {
    const ld pi = 3.141592653589793238462643383279502884L;
    for (int i = 0; i < kPoints; ++i) {
      ld x = std::cos(pi * (ld(i) + 0.75L) / (ld(kPoints) + 0.5L));
      ld derivative = 1;
      for (int iteration = 0; iteration < 100; ++iteration) {
        ld p_prev = 1, p = x;  // P_0, P_1
        for (int k = 2; k <= kPoints; ++k) {
          const ld p_next = (ld(2 * k - 1) * x * p - ld(k - 1) * p_prev) / ld(k);
          p_prev = p;
          p = p_next;
        }
        derivative = ld(kPoints) * (x * p - p_prev) / (x * x - 1);
        const ld step = p / derivative;
        x -= step;
        if (std::fabs(step) < 1e-20L) break;
      }
      node_[i] = x;
      weight_[i] = 2 / ((1 - x * x) * derivative * derivative);
    }
  }

  // int_lo^hi e^{-omega tau} f(tau) dtau for a smooth f, on panels of omega * width <= 0.5.
  template <typename F>
  ld exp_weighted(F f, ld omega, ld lo, ld hi) const {
    if (!(hi > lo)) return 0;
    const int panels = std::max(1, static_cast<int>(std::ceil(omega * (hi - lo) / 0.5L)));
    const ld width = (hi - lo) / ld(panels);
    ld sum = 0;
    for (int p = 0; p < panels; ++p) {
      const ld centre = lo + (ld(p) + 0.5L) * width;
      ld panel = 0;
      for (int i = 0; i < kPoints; ++i) {
        const ld tau = centre + 0.5L * width * node_[i];
        panel += weight_[i] * std::exp(-omega * tau) * f(tau);
      }
      sum += 0.5L * width * panel;
    }
    return sum;
  }

 private:
  ld node_[kPoints]{};
  ld weight_[kPoints]{};
};

const GaussLegendre& quadrature() {
  static const GaussLegendre rule;
  return rule;
}

struct EnvelopeCase {
  ld a_k, a_min, a_max, j_min, j_max, omega, horizon;
};

// b of contract section 4 for one branch, by quadrature of the contract's section 3 definition,
// split at the kink so that each piece is smooth.
ld reference_b(const EnvelopeCase& c, Branch branch, TailMode tail) {
  const bool upper = branch == Branch::Upper;
  const ld cap = upper ? std::max(c.a_max, c.a_k) : std::min(c.a_min, c.a_k);
  const ld slope = upper ? c.j_max : c.j_min;
  const auto envelope = [&](ld tau) {
    return upper ? std::min(c.a_k + c.j_max * tau, cap) : std::max(c.a_k + c.j_min * tau, cap);
  };
  const ld kink = std::min((cap - c.a_k) / slope, c.horizon);
  const ld ramp = quadrature().exp_weighted([&](ld tau) { return c.a_k + slope * tau; }, c.omega,
                                            0.0L, kink);
  const ld flat = quadrature().exp_weighted([&](ld) { return cap; }, c.omega, kink, c.horizon);
  ld b = (ramp + flat) / c.omega;
  if (tail == TailMode::Hold)
    b += std::exp(-c.omega * c.horizon) * envelope(c.horizon) / (c.omega * c.omega);
  return b;
}

ld natural_scale(const EnvelopeCase& c) {
  const ld a = std::max({std::fabs(c.a_k), std::fabs(c.a_min), std::fabs(c.a_max)});
  return a / (c.omega * c.omega);
}

// A random envelope in T's precision: a_k inside and outside its bounds, bounds that may coincide,
// jerk bounds and horizons over orders of magnitude, so that the ramp ends before, at or after T_c.
template <typename T>
EnvelopeCase random_case(cmpc_test::Random& rng) {
  const T a_max = T(rng.uniform(-1.0, 1.0));
  const T a_min = rng.chance(0.1) ? a_max : T(a_max - rng.uniform(0.0, 2.0));
  T a_k = T(rng.uniform(double(a_min) - 1.0, double(a_max) + 1.0));
  if (rng.chance(0.05)) a_k = a_max;
  if (rng.chance(0.05)) a_k = a_min;
  const T j_max = T(rng.log_uniform(0.01, 100.0));
  const T j_min = T(-rng.log_uniform(0.01, 100.0));
  const T omega = rng.chance(0.1) ? std::sqrt(T(9.81) / T(0.26)) : T(rng.uniform(0.5, 30.0));
  const T horizon = T(rng.log_uniform(0.02, 3.0));
  return EnvelopeCase{ld(a_k), ld(a_min), ld(a_max), ld(j_min), ld(j_max), ld(omega), ld(horizon)};
}

template <typename T>
cmpc::DisturbanceBounds<T> bounds_of(const EnvelopeCase& c) {
  cmpc::DisturbanceBounds<T> b;
  b.a_min = T(c.a_min);
  b.a_max = T(c.a_max);
  b.j_min = T(c.j_min);
  b.j_max = T(c.j_max);
  return b;
}

// What the random draws covered, so that a change of generator cannot quietly drop a case.
struct Coverage {
  int ramp_ends_inside = 0, ramp_runs_past_horizon = 0, flat_from_start = 0;
  int series_branch = 0, direct_branch = 0;
  int above = 0, below = 0;
};

template <typename T>
void check_random_envelopes(std::uint64_t seed, int count, double tol) {
  cmpc_test::Random rng(seed);
  Coverage cov;
  double worst = 0;
  for (int n = 0; n < count; ++n) {
    const EnvelopeCase c = random_case<T>(rng);
    const cmpc::EnvelopeSample<T> env = cmpc::make_envelope(bounds_of<T>(c), T(c.a_k));
    cov.above += env.above_bound;
    cov.below += env.below_bound;
    for (Branch branch : {Branch::Upper, Branch::Lower}) {
      const cmpc::EnvelopeBranch<T>& br = env.branch(branch);
      if (br.t_cap == T(0)) ++cov.flat_from_start;
      else if (ld(br.t_cap) < c.horizon) ++cov.ramp_ends_inside;
      else ++cov.ramp_runs_past_horizon;
      (c.omega * std::min(ld(br.t_cap), c.horizon) < 0.5L ? cov.series_branch : cov.direct_branch)++;
      for (TailMode tail : {TailMode::Truncated, TailMode::Hold}) {
        const ld q = reference_b(c, branch, tail);
        const ld b = ld(cmpc::envelope_integral(br, T(c.omega), T(c.horizon), tail));
        const ld allowed = ld(tol) * std::max(std::fabs(q), natural_scale(c));
        const double err = double(std::fabs(b - q) / std::max(std::fabs(q), natural_scale(c)));
        worst = std::max(worst, err);
        if (!(std::fabs(b - q) <= allowed)) {
          FAIL(("b differs from quadrature at case " + std::to_string(n) +
                ": b=" + std::to_string(double(b)) + " q=" + std::to_string(double(q)))
                   .c_str());
        }
      }
    }
  }
  // Every regime must have been exercised often enough to matter.
  CHECK(cov.ramp_ends_inside > count / 10);
  CHECK(cov.ramp_runs_past_horizon > count / 10);
  CHECK(cov.flat_from_start > count / 10);
  CHECK(cov.series_branch > count / 10);
  CHECK(cov.direct_branch > count / 10);
  CHECK(cov.above > count / 20);
  CHECK(cov.below > count / 20);
  CHECK(worst > 0);  // the comparison saw real arithmetic, not identical code paths
}

}  // namespace

TEST_GROUP(QuadratureReference){};

// The reference must itself be good to well below the tolerance it enforces.
TEST(QuadratureReference, IntegratesKnownFunctionsToLongDoublePrecision) {
  for (ld omega : {0.5L, 6.1425L, 30.0L}) {
    for (ld horizon : {0.02L, 1.0L, 3.0L}) {
      const ld exact0 = -std::expm1(-omega * horizon) / omega;
      const ld q0 = quadrature().exp_weighted([](ld) { return 1.0L; }, omega, 0.0L, horizon);
      CHECK(std::fabs(q0 - exact0) <= 1e-17L * exact0);
      // int_0^T tau e^{-w tau} = (1 - e^{-wT}(1 + wT)) / w^2, here evaluated where it does not cancel
      const ld x = omega * horizon;
      const ld exact1 = (1 - std::exp(-x) * (1 + x)) / (omega * omega);
      const ld q1 = quadrature().exp_weighted([](ld tau) { return tau; }, omega, 0.0L, horizon);
      CHECK(std::fabs(q1 - exact1) <= 1e-15L * exact1);
    }
  }
}

TEST_GROUP(EnvelopeIntegral){};

TEST(EnvelopeIntegral, MatchesQuadratureOnRandomEnvelopesDouble) {
  check_random_envelopes<double>(20240601, 4000, 1e-12);
}

TEST(EnvelopeIntegral, MatchesQuadratureOnRandomEnvelopesFloat) {
  check_random_envelopes<float>(20240602, 4000, 1e-6);
}

// The paper's x axis: the ramp of +-1 m/s^3 from a_k = 0 reaches +-0.04 at 0.04 s, inside T_c.
TEST(EnvelopeIntegral, MatchesQuadratureForThePaperAxis) {
  const EnvelopeCase c{0.0L, -0.04L, 0.04L, -1.0L, 1.0L, std::sqrt(9.81L / 0.26L), 1.0L};
  const auto env = cmpc::make_envelope(bounds_of<double>(c), 0.0);
  DOUBLES_EQUAL(0.04, env.upper.t_cap, 1e-15);
  for (TailMode tail : {TailMode::Truncated, TailMode::Hold}) {
    const double bu = cmpc::envelope_integral(env.upper, double(c.omega), 1.0, tail);
    const double bl = cmpc::envelope_integral(env.lower, double(c.omega), 1.0, tail);
    DOUBLES_EQUAL(double(reference_b(c, Branch::Upper, tail)), bu, 1e-12 * double(natural_scale(c)));
    DOUBLES_EQUAL(double(reference_b(c, Branch::Lower, tail)), bl, 1e-12 * double(natural_scale(c)));
    DOUBLES_EQUAL(-bu, bl, 1e-17);  // symmetric bounds, a_k = 0
    CHECK(bu > 0);
  }
}

TEST_GROUP(EnvelopeShape){};

template <typename T>
void check_envelope_shape(std::uint64_t seed) {
  cmpc_test::Random rng(seed);
  for (int n = 0; n < 2000; ++n) {
    const EnvelopeCase c = random_case<T>(rng);
    const T a_k = T(c.a_k);
    const cmpc::EnvelopeSample<T> env = cmpc::make_envelope(bounds_of<T>(c), a_k);
    // Reported, never clamped: both branches start exactly at the measurement.
    CHECK(env.upper.at(T(0)) == a_k);
    CHECK(env.lower.at(T(0)) == a_k);
    CHECK_EQUAL(ld(a_k) > c.a_max, env.above_bound);
    CHECK_EQUAL(ld(a_k) < c.a_min, env.below_bound);
    CHECK_EQUAL(env.above_bound || env.below_bound, env.bound_violation());
    // The contract's min/max form at sample times, up to the rounding of the kink time.
    const ld scale = std::max({std::fabs(c.a_k), std::fabs(c.a_min), std::fabs(c.a_max)});
    const ld eps = ld(std::numeric_limits<T>::epsilon());
    for (int s = 0; s <= 20; ++s) {
      const T tau = T(c.horizon * ld(s) / 20.0L);
      const ld up = std::min(c.a_k + c.j_max * ld(tau), std::max(c.a_max, c.a_k));
      const ld lo = std::max(c.a_k + c.j_min * ld(tau), std::min(c.a_min, c.a_k));
      CHECK(std::fabs(ld(env.upper.at(tau)) - up) <= 8 * eps * scale);
      CHECK(std::fabs(ld(env.lower.at(tau)) - lo) <= 8 * eps * scale);
      CHECK(env.lower.at(tau) <= env.upper.at(tau));
    }
  }
}

TEST(EnvelopeShape, StartsAtTheMeasurementAndFollowsTheContractDouble) { check_envelope_shape<double>(7); }
TEST(EnvelopeShape, StartsAtTheMeasurementAndFollowsTheContractFloat) { check_envelope_shape<float>(8); }

TEST(EnvelopeShape, MeasurementOutsideItsBoundsIsReportedAndFlat) {
  cmpc::DisturbanceBounds<double> bounds;
  bounds.a_min = -0.04;
  bounds.a_max = 0.04;
  const auto above = cmpc::make_envelope(bounds, 0.1);
  CHECK(above.above_bound);
  CHECK_FALSE(above.below_bound);
  // Above a_max the upper envelope cannot rise further; the lower one still falls to a_min.
  DOUBLES_EQUAL(0.1, above.upper.at(0.5), 0.0);
  DOUBLES_EQUAL(0.1 - 0.1, above.lower.at(0.1), 1e-16);
  DOUBLES_EQUAL(-0.04, above.lower.at(0.9), 0.0);
  const auto below = cmpc::make_envelope(bounds, -0.3);
  CHECK(below.below_bound);
  CHECK_FALSE(below.above_bound);
  DOUBLES_EQUAL(-0.3, below.lower.at(0.7), 0.0);
  DOUBLES_EQUAL(0.04, below.upper.at(0.9), 0.0);
  const auto on_bound = cmpc::make_envelope(bounds, 0.04);
  CHECK_FALSE(on_bound.bound_violation());
}

// The assembled tick uses these b: rhs_j = xi - b_j (C1), rhs = xi - b with the constant-a_k
// envelope (C2), and the violation flag reaches the tick's telemetry.
TEST_GROUP(TickStabilityRows){};

template <typename T>
void check_tick_rows(TailMode tail, double tol) {
  const auto params = cmpc_test::paper_params_x<T>(tail);
  const cmpc::GaitParams<T> gait{};
  cmpc::ContingencyMpc<T, 100, 1> c1;
  cmpc::RegularMpc<T, 100> c2;
  CHECK(c1.configure(params, gait, cmpc::Axis::X) == cmpc::Status::Ok);
  CHECK(c2.configure(params, gait, cmpc::Axis::X) == cmpc::Status::Ok);
  const ld omega = std::sqrt(ld(params.model.g) / ld(params.model.l));
  const ld horizon = ld(params.horizon_time);
  cmpc_test::Random rng(99);
  cmpc::CondensedQp<T, 100> qp;
  for (int n = 0; n < 200; ++n) {
    cmpc::AxisMeasurement<T> m;
    m.com = T(rng.uniform(-0.5, 0.5));
    m.com_vel = T(rng.uniform(-0.5, 0.5));
    m.surface_acc = T(rng.uniform(-0.1, 0.1));  // often outside +-0.04
    const ld xi = ld(m.com) + ld(m.com_vel) / omega;
    const EnvelopeCase c{ld(m.surface_acc), ld(params.bounds.a_min), ld(params.bounds.a_max),
                         ld(params.bounds.j_min), ld(params.bounds.j_max), omega, horizon};
    // xi is a sum of com and com_vel / omega: its rounding scales with the terms, not the sum.
    const ld scale = natural_scale(c) + std::fabs(ld(m.com)) + std::fabs(ld(m.com_vel)) / omega;
    const bool violation = ld(m.surface_acc) > c.a_max || ld(m.surface_acc) < c.a_min;
    cmpc::TickTerms<T> terms;
    CHECK(c1.assemble(n, m, T(0), qp, terms) == cmpc::Status::Ok);
    CHECK(std::fabs(ld(terms.dcm) - xi) <= ld(tol) * scale);
    const ld bu = reference_b(c, Branch::Upper, tail), bl = reference_b(c, Branch::Lower, tail);
    CHECK(std::fabs(ld(terms.b[0]) - bu) <= ld(tol) * scale);
    CHECK(std::fabs(ld(terms.b[1]) - bl) <= ld(tol) * scale);
    CHECK(std::fabs(ld(qp.rhs[0]) - (xi - bu)) <= ld(tol) * scale);
    CHECK(std::fabs(ld(qp.rhs[1]) - (xi - bl)) <= ld(tol) * scale);
    CHECK_EQUAL(violation, terms.bound_violation);

    CHECK(c2.assemble(n, m, T(0), qp, terms) == cmpc::Status::Ok);
    const ld b2 = quadrature().exp_weighted([&](ld) { return c.a_k; }, omega, 0.0L, horizon) / omega +
                  (tail == TailMode::Hold ? std::exp(-omega * horizon) * c.a_k / (omega * omega) : 0.0L);
    CHECK(std::fabs(ld(terms.b[0]) - b2) <= ld(tol) * scale);
    CHECK(std::fabs(ld(qp.rhs[0]) - (xi - b2)) <= ld(tol) * scale);
    CHECK_EQUAL(violation, terms.bound_violation);
  }
}

TEST(TickStabilityRows, FollowTheEnvelopeIntegralDouble) {
  check_tick_rows<double>(TailMode::Hold, 1e-12);
  check_tick_rows<double>(TailMode::Truncated, 1e-12);
}

TEST(TickStabilityRows, FollowTheEnvelopeIntegralFloat) {
  check_tick_rows<float>(TailMode::Hold, 1e-6);
  check_tick_rows<float>(TailMode::Truncated, 1e-6);
}
