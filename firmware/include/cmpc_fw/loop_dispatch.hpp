// The one dispatch from a run-time controller choice (kind, N, n) to the compiled ControlLoop
// controllers: cmpc-fw, cmpc-fw-lockstep, cmpc-sil and cmpc-replay all go through it. The
// firmware's horizons are a sub-list of core's (cmpc/supported_sizes.hpp), checked at compile
// time; C1 runs with n = 1 (the flight controller's contingency length). Adding a horizon: add it
// here (it must be in core's list).
#pragma once
#include <utility>

#include "cmpc/axis_controller.hpp"
#include "cmpc/supported_sizes.hpp"

// X(N) for every horizon the firmware executables are built for.
#define CMPC_FW_FOR_EACH_HORIZON(X) X(20) X(100)

namespace cmpc::fw {

namespace detail {
#define CMPC_FW_DETAIL_ITEM(N) , N
using FirmwareHorizons = std::integer_sequence<int CMPC_FW_FOR_EACH_HORIZON(CMPC_FW_DETAIL_ITEM)>;
#undef CMPC_FW_DETAIL_ITEM
template <int... Ns>
constexpr bool listed(int v, std::integer_sequence<int, Ns...>) {
  return ((v == Ns) || ...);
}
template <int... Ns>
constexpr bool all_in_core(std::integer_sequence<int, Ns...>) {
  return (listed(Ns, SupportedHorizons{}) && ...);
}
static_assert(all_in_core(FirmwareHorizons{}), "every firmware horizon must be one of core's supported horizons");
}  // namespace detail

inline constexpr int kFirmwareContingency = 1;  // C1's n in the firmware executables

constexpr bool firmware_horizon(int N) { return detail::listed(N, detail::FirmwareHorizons{}); }

// "20, 100"
#define CMPC_FW_DETAIL_TEXT(N) ", " #N
inline constexpr const char* kFirmwareHorizonsText = &(CMPC_FW_FOR_EACH_HORIZON(CMPC_FW_DETAIL_TEXT))[2];
#undef CMPC_FW_DETAIL_TEXT

template <typename Controller>
struct ControllerTag {
  using type = Controller;
};

namespace detail {
template <typename Scalar, int kN, typename F>
bool dispatch_one(ControllerKind kind, int N, F& f) {
  if (N != kN) return false;
  if (kind == ControllerKind::Contingency)
    f(ControllerTag<ContingencyAxisController<Scalar, kN, kFirmwareContingency>>{});
  else
    f(ControllerTag<RegularAxisController<Scalar, kN>>{});
  return true;
}
template <typename Scalar, typename F, int... Ns>
bool dispatch_listed(ControllerKind kind, int N, F& f, std::integer_sequence<int, Ns...>) {
  return (dispatch_one<Scalar, Ns>(kind, N, f) || ...);
}
}  // namespace detail

// Calls f(ControllerTag<Controller>{}) for the controller of (kind, N, n) in Scalar and returns
// true, or returns false when the firmware is not built for it (N not listed, or C1 with n != 1).
template <typename Scalar, typename F>
bool dispatch_controller(ControllerKind kind, int N, int n, F&& f) {
  if (kind == ControllerKind::Contingency && n != kFirmwareContingency) return false;
  return detail::dispatch_listed<Scalar>(kind, N, f, detail::FirmwareHorizons{});
}

}  // namespace cmpc::fw
