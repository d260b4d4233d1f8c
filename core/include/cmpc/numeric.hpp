// Small numeric helpers shared by the core (no allocation, no exceptions).
#pragma once
#include <cmath>
#include <limits>

namespace cmpc {

template <typename T>
constexpr bool is_finite(T v) {
  return std::isfinite(v);
}

// Tolerance for deciding on which side of a gait phase boundary a time falls. Times are computed as
// k * dt, so a boundary such as 0.25 s can land one ulp either side of itself.
template <typename T>
constexpr T phase_tolerance() {
  return T(1024) * std::numeric_limits<T>::epsilon();
}

}  // namespace cmpc
