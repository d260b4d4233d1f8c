// The one list of horizon capacities N and contingency lengths n that the library is built and
// tested with. Written once as X-macros, so that the explicit instantiations in
// core/src/core_instantiations.cpp and the host tools' dispatch (cmpc_tools/horizons.hpp re-exports
// these) cannot disagree. Any other N >= 1 still compiles; this is what is instantiated and checked.
#pragma once
#include <utility>

// X(N) for every supported horizon capacity N.
#define CMPC_FOR_EACH_HORIZON(X) X(20) X(50) X(100) X(200)
// X(N, n) for every supported contingency length n (1 <= n <= kMaxCoupled), at a given N.
#define CMPC_FOR_EACH_COUPLED(X, N) X(N, 1) X(N, 2) X(N, 3)

namespace cmpc {

#define CMPC_DETAIL_LIST_ITEM(N) , N
#define CMPC_DETAIL_COUPLED_ITEM(N, n) , n
using SupportedHorizons = std::integer_sequence<int CMPC_FOR_EACH_HORIZON(CMPC_DETAIL_LIST_ITEM)>;
using SupportedCoupled = std::integer_sequence<int CMPC_FOR_EACH_COUPLED(CMPC_DETAIL_COUPLED_ITEM, 0)>;
#undef CMPC_DETAIL_LIST_ITEM
#undef CMPC_DETAIL_COUPLED_ITEM

namespace detail {
template <int... Ns>
constexpr int last_of(std::integer_sequence<int, Ns...>) {
  int v = 0;
  ((v = Ns), ...);
  return v;
}
}  // namespace detail

inline constexpr int kMaxCoupled = detail::last_of(SupportedCoupled{});  // n in 1..kMaxCoupled
static_assert(kMaxCoupled == static_cast<int>(SupportedCoupled::size()), "n is listed as 1, 2, ..., kMaxCoupled");

}  // namespace cmpc
