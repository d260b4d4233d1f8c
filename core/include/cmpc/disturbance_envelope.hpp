// Worst-case envelope of the surface acceleration over the horizon (contract section 3, paper
// section III-A) and its contribution b to the stability constraint (contract section 4, eq. 11),
// in closed form.
#pragma once
#include <cmath>

#include "cmpc/numeric.hpp"
#include "cmpc/status.hpp"

namespace cmpc {

enum class TailMode : unsigned char {
  Truncated,  // the paper's literal eq. 9: the integral stops at T_c
  Hold,       // default: last ZMP and last envelope value persist after the horizon
};

// The tail mode's one name, in configs (horizon.tail), files and reports.
constexpr const char* to_string(TailMode t) { return t == TailMode::Hold ? "hold" : "truncated"; }

enum class Branch : unsigned char { Upper = 0, Lower = 1 };

template <typename T>
struct DisturbanceBounds {
  T a_min = T(0);   // m/s^2
  T a_max = T(0);   // m/s^2
  T j_min = T(-1);  // m/s^3, < 0
  T j_max = T(1);   // m/s^3, > 0
};

template <typename T>
[[nodiscard]] constexpr Status validate(const DisturbanceBounds<T>& b) {
  if (!is_finite(b.a_min) || !is_finite(b.a_max) || !is_finite(b.j_min) || !is_finite(b.j_max))
    return Status::InvalidBounds;
  if (b.a_min > b.a_max || !(b.j_min < T(0)) || !(b.j_max > T(0))) return Status::InvalidBounds;
  return Status::Ok;
}

// phi(x) = 1 - e^{-x} (1 + x), accurate for small x where the direct form cancels.
template <typename T>
T one_minus_exp_times_one_plus(T x) {
  if (x < T(0.5)) {
    // sum_{k>=2} (-1)^k (k-1) x^k / k!; a fixed number of terms keeps the cost constant.
    T term = x * x / T(2);  // x^k / k! at k = 2
    T sum = T(0);
    for (int k = 2; k < 26; ++k) {
      const T signed_term = (k % 2 == 0 ? T(1) : T(-1)) * T(k - 1) * term;
      sum += signed_term;
      term *= x / T(k + 1);
    }
    return sum;
  }
  return T(1) - std::exp(-x) * (T(1) + x);
}

// One branch of the envelope for a measurement a_k: a(tau) = a_k + slope * tau until it reaches
// `cap`, then cap. A measurement beyond its bound makes cap = a_k (flat envelope), so the envelope
// still contains a_k at tau = 0.
template <typename T>
struct EnvelopeBranch {
  T a0 = T(0);
  T slope = T(0);
  T cap = T(0);
  T t_cap = T(0);  // time the ramp reaches the cap, >= 0 (may exceed T_c)

  T at(T tau) const { return tau < t_cap ? a0 + slope * tau : cap; }
};

template <typename T>
struct EnvelopeSample {
  EnvelopeBranch<T> upper{};
  EnvelopeBranch<T> lower{};
  bool above_bound = false;  // a_k > a_max: telemetry, never clamped
  bool below_bound = false;  // a_k < a_min
  bool bound_violation() const { return above_bound || below_bound; }
  const EnvelopeBranch<T>& branch(Branch b) const { return b == Branch::Upper ? upper : lower; }
};

template <typename T>
EnvelopeSample<T> make_envelope(const DisturbanceBounds<T>& bounds, T a_k) {
  EnvelopeSample<T> e;
  e.above_bound = a_k > bounds.a_max;
  e.below_bound = a_k < bounds.a_min;
  e.upper.a0 = a_k;
  e.upper.slope = bounds.j_max;
  e.upper.cap = a_k > bounds.a_max ? a_k : bounds.a_max;
  e.upper.t_cap = (e.upper.cap - a_k) / bounds.j_max;
  e.lower.a0 = a_k;
  e.lower.slope = bounds.j_min;
  e.lower.cap = a_k < bounds.a_min ? a_k : bounds.a_min;
  e.lower.t_cap = (e.lower.cap - a_k) / bounds.j_min;
  return e;
}

// b = (1/omega) * int_0^{T_c} e^{-omega tau} a(tau) dtau (+ the hold tail), exact for the
// piecewise-linear branch.
template <typename T>
T envelope_integral(const EnvelopeBranch<T>& br, T omega, T horizon_time, TailMode tail) {
  const T t_ramp = br.t_cap < horizon_time ? br.t_cap : horizon_time;
  const T x = omega * t_ramp;
  const T e_ramp = std::exp(-x);
  const T e_end = std::exp(-omega * horizon_time);
  // int_0^{t_ramp} e^{-w tau} d tau and int_0^{t_ramp} tau e^{-w tau} d tau
  const T i0 = -std::expm1(-x) / omega;
  const T i1 = one_minus_exp_times_one_plus(x) / (omega * omega);
  const T i_flat = (e_ramp - e_end) / omega;
  T b = (br.a0 * i0 + br.slope * i1 + br.cap * i_flat) / omega;
  if (tail == TailMode::Hold) b += e_end * br.at(horizon_time) / (omega * omega);
  return b;
}

}  // namespace cmpc
