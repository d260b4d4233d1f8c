// The kernel's view of a CAN interface, over rtnetlink (what `ip -details link show can0` prints):
// whether a controller with a driver is behind it (link kind "can"; vcan and vxcan have none), its
// state (IFLA_CAN_STATE), bit rate, restart-ms and error counters; and the manual restart that
// `ip link set can0 type can restart` sends. Blocking-free: the kernel answers a link request
// before the request's send returns, so the answer is read with MSG_DONTWAIT. No heap, no throw.
#pragma once
#include <cstddef>
#include <cstdint>

#include "cmpc_hal/can_bus.hpp"

namespace cmpc::hal {

struct CanLinkInfo {
  bool up = false;             // IFF_UP
  bool is_controller = false;  // link kind "can": a CAN controller and its driver
  bool has_state = false;      // IFLA_CAN_STATE was present
  BusState state = BusState::Down;  // the controller's state; Down when stopped or sleeping
  std::uint32_t bitrate = 0;        // bit/s (IFLA_CAN_BITTIMING), 0 when not set
  std::uint32_t restart_ms = 0;     // 0: the kernel leaves a bus-off controller off the bus
  bool has_error_counters = false;  // IFLA_CAN_BERR_COUNTER (drivers that can read them)
  std::uint16_t tx_errors = 0;      // TEC
  std::uint16_t rx_errors = 0;      // REC
  std::uint32_t txqueuelen = 0;     // IFLA_TXQLEN: frames the qdisc holds before ENOBUFS
  char kind[16] = {};               // IFLA_INFO_KIND: "can", "vcan", "vxcan", "" (none)
};

// Parses one RTM_NEWLINK message (netlink header included) into `out`; false when it is not one
// or is truncated. Separate from the query so that it can be tested without a CAN interface.
bool parse_can_link(const void* message, std::size_t length, CanLinkInfo& out);

// Asks the kernel for interface `ifindex`. 0 on success, else an errno (ENODEV: no such index).
int query_can_link(int ifindex, CanLinkInfo& out);

// `ip link set <if> type can restart`: restarts a bus-off controller now. 0 on success, else the
// kernel's errno: EPERM without CAP_NET_ADMIN, EINVAL when restart-ms is set (the kernel restarts
// it then), EBUSY when it is not bus-off, EOPNOTSUPP for a link that is not a CAN controller.
int restart_can_link(int ifindex);

// One warning line when the interface is set up so that a bus-off would not end by itself
// (a controller with restart-ms 0); nullptr when there is nothing to warn about.
const char* describe_link_setup(const CanLinkInfo& link, const char* interface_name, char* buffer,
                                std::size_t size);

}  // namespace cmpc::hal
