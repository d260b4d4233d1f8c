// Small numeric helpers shared by the core (no allocation, no exceptions).
#pragma once
#include <cmath>
#include <limits>

// Keeps a function out of line. For the few functions whose frame holds a large temporary (the
// straight-walk planner's footstep queue, ~1 KiB in double): inlined into a tick, that frame would
// stay allocated under the solver's deeper calls and add to the worst-case stack the bare-metal
// images' RAM budget counts; out of line it is released before the solve.
#if defined(__GNUC__) || defined(__clang__)
#define CMPC_NOINLINE __attribute__((noinline))
#else
#define CMPC_NOINLINE
#endif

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
