// The host tools' view of the one list of horizons N and contingency lengths n, which lives in core
// (cmpc/supported_sizes.hpp) so that core's explicit instantiations use it too. It drives the
// simulator's config check (horizon.N, horizon.n), its dispatch to the per-N instantiations
// (tools/sim/src/closed_loop_n<N>.cpp, each of which static_asserts its N is listed), and
// `cmpc-qp gen --sine --horizon`. Adding a horizon: add it to CMPC_FOR_EACH_HORIZON and add its
// closed_loop_n<N>.cpp.
#pragma once
#include <string>
#include <type_traits>
#include <utility>

#include "cmpc/supported_sizes.hpp"

namespace cmpc::tools {

using cmpc::kMaxCoupled;
using cmpc::SupportedCoupled;
using cmpc::SupportedHorizons;

#define CMPC_TOOLS_DETAIL_ITEM(N) N,
inline constexpr int kSupportedHorizons[] = {CMPC_FOR_EACH_HORIZON(CMPC_TOOLS_DETAIL_ITEM)};
#undef CMPC_TOOLS_DETAIL_ITEM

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

// Calls f(std::integral_constant<int, V>{}) for the listed V equal to `value`; false if none is.
template <typename F, int... Vs>
bool dispatch_listed(int value, F&& f, std::integer_sequence<int, Vs...>) {
  return ((value == Vs ? (f(std::integral_constant<int, Vs>{}), true) : false) || ...);
}
// The same over the horizons N, and over the contingency lengths n.
template <typename F>
bool dispatch_horizon(int horizon, F&& f) {
  return dispatch_listed(horizon, std::forward<F>(f), SupportedHorizons{});
}
template <typename F>
bool dispatch_coupled(int coupled, F&& f) {
  return dispatch_listed(coupled, std::forward<F>(f), SupportedCoupled{});
}

}  // namespace cmpc::tools
