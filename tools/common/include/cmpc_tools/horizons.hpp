// The one list of horizons N compiled into the host tools (and of contingency lengths n). It drives
// the simulator's config check (horizon.N), its dispatch to the per-N instantiations
// (tools/sim/src/closed_loop_n<N>.cpp, each of which static_asserts its N is listed here), and
// `cmpc-qp gen --sine --horizon`. Adding a horizon: add it here and add its closed_loop_n<N>.cpp.
#pragma once
#include <string>
#include <type_traits>
#include <utility>

namespace cmpc::tools {

using SupportedHorizons = std::integer_sequence<int, 20, 50, 100, 200>;
inline constexpr int kSupportedHorizons[] = {20, 50, 100, 200};
inline constexpr int kMaxCoupled = 3;  // n in 1..kMaxCoupled with every N

constexpr bool is_supported_horizon(int N) {
  for (int h : kSupportedHorizons)
    if (h == N) return true;
  return false;
}

inline std::string supported_horizons_text() {  // "20, 50, 100, 200"
  std::string s;
  for (int N : kSupportedHorizons) s += (s.empty() ? "" : ", ") + std::to_string(N);
  return s;
}

// Calls f(std::integral_constant<int, N>{}) for the listed N equal to `horizon`; false if none is.
template <typename F, int... Ns>
bool dispatch_horizon(int horizon, F&& f, std::integer_sequence<int, Ns...>) {
  return ((horizon == Ns ? (f(std::integral_constant<int, Ns>{}), true) : false) || ...);
}
template <typename F>
bool dispatch_horizon(int horizon, F&& f) {
  return dispatch_horizon(horizon, std::forward<F>(f), SupportedHorizons{});
}

}  // namespace cmpc::tools
