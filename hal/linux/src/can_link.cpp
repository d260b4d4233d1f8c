#include "cmpc_hal/can_link.hpp"

#include <linux/can/netlink.h>
#include <linux/if_link.h>
#include <linux/netlink.h>
#include <linux/rtnetlink.h>
#include <net/if.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace cmpc::hal {
namespace {

// An answer to one link request: the link's attributes without statistics are well under 4 KiB
// (measured with `ip -d link` on Debian's 6.1 kernels: about 1.5 KiB for a CAN link).
constexpr std::size_t kAnswerCapacity = 8192;

std::uint32_t read_u32(const rtattr* a) {
  std::uint32_t v = 0;
  if (RTA_PAYLOAD(a) >= sizeof(v)) std::memcpy(&v, RTA_DATA(a), sizeof(v));
  return v;
}

BusState from_can_state(std::uint32_t s) {
  switch (s) {
    case CAN_STATE_ERROR_ACTIVE: return BusState::Active;
    case CAN_STATE_ERROR_WARNING: return BusState::Warning;
    case CAN_STATE_ERROR_PASSIVE: return BusState::Passive;
    case CAN_STATE_BUS_OFF: return BusState::BusOff;
    default: return BusState::Down;  // stopped, sleeping, unknown
  }
}

void parse_can_data(const rtattr* data, CanLinkInfo& out) {
  int len = static_cast<int>(RTA_PAYLOAD(data));
  for (const rtattr* a = static_cast<const rtattr*>(RTA_DATA(data)); RTA_OK(a, len); a = RTA_NEXT(a, len)) {
    switch (a->rta_type & NLA_TYPE_MASK) {
      case IFLA_CAN_STATE:
        out.has_state = true;
        out.state = from_can_state(read_u32(a));
        break;
      case IFLA_CAN_RESTART_MS: out.restart_ms = read_u32(a); break;
      case IFLA_CAN_BITTIMING: out.bitrate = read_u32(a); break;  // can_bittiming's first field
      case IFLA_CAN_BERR_COUNTER:
        if (RTA_PAYLOAD(a) >= sizeof(can_berr_counter)) {
          can_berr_counter c{};
          std::memcpy(&c, RTA_DATA(a), sizeof(c));
          out.has_error_counters = true;
          out.tx_errors = c.txerr;
          out.rx_errors = c.rxerr;
        }
        break;
      default: break;
    }
  }
}

void parse_link_info(const rtattr* info, CanLinkInfo& out) {
  const rtattr* data = nullptr;
  int len = static_cast<int>(RTA_PAYLOAD(info));
  for (const rtattr* a = static_cast<const rtattr*>(RTA_DATA(info)); RTA_OK(a, len); a = RTA_NEXT(a, len)) {
    const int type = a->rta_type & NLA_TYPE_MASK;
    if (type == IFLA_INFO_KIND) {
      const std::size_t n = RTA_PAYLOAD(a) < sizeof(out.kind) ? RTA_PAYLOAD(a) : sizeof(out.kind) - 1;
      std::memcpy(out.kind, RTA_DATA(a), n);
      out.kind[sizeof(out.kind) - 1] = '\0';
    } else if (type == IFLA_INFO_DATA) {
      data = a;
    }
  }
  out.is_controller = std::strcmp(out.kind, "can") == 0;
  if (out.is_controller && data != nullptr) parse_can_data(data, out);
}

// Appends one attribute to the message in `buf` (its nlmsg_len grows); nullptr when it does not fit.
rtattr* append(nlmsghdr* msg, std::size_t capacity, unsigned short type, const void* payload, std::size_t size) {
  const std::size_t at = NLMSG_ALIGN(msg->nlmsg_len);
  const std::size_t total = RTA_LENGTH(size);
  if (at + RTA_ALIGN(total) > capacity) return nullptr;
  auto* a = reinterpret_cast<rtattr*>(reinterpret_cast<char*>(msg) + at);
  a->rta_type = type;
  a->rta_len = static_cast<unsigned short>(total);
  if (size > 0) std::memcpy(RTA_DATA(a), payload, size);
  msg->nlmsg_len = static_cast<std::uint32_t>(at + RTA_ALIGN(total));
  return a;
}
void close_nest(nlmsghdr* msg, rtattr* nest) {
  nest->rta_len = static_cast<unsigned short>(reinterpret_cast<char*>(msg) + msg->nlmsg_len -
                                              reinterpret_cast<char*>(nest));
}

// Sends `request` on a fresh rtnetlink socket and reads the one answer into `answer`. Returns the
// answer's length, or minus an errno.
long transact(nlmsghdr* request, void* answer, std::size_t capacity) {
  const int fd = socket(AF_NETLINK, SOCK_RAW | SOCK_CLOEXEC, NETLINK_ROUTE);
  if (fd < 0) return -errno;
  sockaddr_nl kernel{};
  kernel.nl_family = AF_NETLINK;
  long result = 0;
  if (sendto(fd, request, request->nlmsg_len, 0, reinterpret_cast<const sockaddr*>(&kernel), sizeof(kernel)) < 0) {
    result = -errno;
  } else {
    // The kernel handles a link request inside sendto(): the answer is already queued.
    const ssize_t n = recv(fd, answer, capacity, MSG_DONTWAIT | MSG_TRUNC);
    if (n < 0) result = -errno;
    else if (static_cast<std::size_t>(n) > capacity) result = -EMSGSIZE;
    else result = static_cast<long>(n);
  }
  ::close(fd);
  return result;
}

// The errno of an NLMSG_ERROR answer (0 for an acknowledgement), or EPROTO for anything else.
int error_of(const nlmsghdr* h, std::size_t n) {
  if (!NLMSG_OK(h, n) || h->nlmsg_type != NLMSG_ERROR || h->nlmsg_len < NLMSG_LENGTH(sizeof(nlmsgerr))) return EPROTO;
  nlmsgerr e{};
  std::memcpy(&e, NLMSG_DATA(h), sizeof(e));
  return -e.error;
}

struct alignas(nlmsghdr) Request {
  char bytes[512];
};
struct alignas(nlmsghdr) Answer {
  char bytes[kAnswerCapacity];
};

}  // namespace

bool parse_can_link(const void* message, std::size_t length, CanLinkInfo& out) {
  out = CanLinkInfo{};
  const auto* h = static_cast<const nlmsghdr*>(message);
  if (message == nullptr || !NLMSG_OK(h, length) || h->nlmsg_type != RTM_NEWLINK ||
      h->nlmsg_len < NLMSG_LENGTH(sizeof(ifinfomsg))) {
    return false;
  }
  const auto* ifi = static_cast<const ifinfomsg*>(NLMSG_DATA(h));
  out.up = (ifi->ifi_flags & IFF_UP) != 0;
  int len = static_cast<int>(h->nlmsg_len - NLMSG_LENGTH(sizeof(ifinfomsg)));
  for (const rtattr* a = IFLA_RTA(ifi); RTA_OK(a, len); a = RTA_NEXT(a, len)) {
    const int type = a->rta_type & NLA_TYPE_MASK;
    if (type == IFLA_LINKINFO) parse_link_info(a, out);
    else if (type == IFLA_TXQLEN) out.txqueuelen = read_u32(a);
  }
  if (!out.up) out.state = BusState::Down;
  return true;
}

int query_can_link(int ifindex, CanLinkInfo& out) {
  out = CanLinkInfo{};
  if (ifindex <= 0) return ENODEV;
  Request req{};
  auto* h = reinterpret_cast<nlmsghdr*>(req.bytes);
  h->nlmsg_len = NLMSG_LENGTH(sizeof(ifinfomsg));
  h->nlmsg_type = RTM_GETLINK;
  h->nlmsg_flags = NLM_F_REQUEST;
  auto* ifi = static_cast<ifinfomsg*>(NLMSG_DATA(h));
  ifi->ifi_family = AF_UNSPEC;
  ifi->ifi_index = ifindex;
  const std::uint32_t mask = RTEXT_FILTER_SKIP_STATS;
  if (append(h, sizeof(req.bytes), IFLA_EXT_MASK, &mask, sizeof(mask)) == nullptr) return EMSGSIZE;
  Answer ans;
  const long n = transact(h, ans.bytes, sizeof(ans.bytes));
  if (n < 0) return static_cast<int>(-n);
  const auto* a = reinterpret_cast<const nlmsghdr*>(ans.bytes);
  if (NLMSG_OK(a, static_cast<std::size_t>(n)) && a->nlmsg_type == NLMSG_ERROR) return error_of(a, static_cast<std::size_t>(n));
  return parse_can_link(ans.bytes, static_cast<std::size_t>(n), out) ? 0 : EPROTO;
}

int restart_can_link(int ifindex) {
  if (ifindex <= 0) return ENODEV;
  Request req{};
  auto* h = reinterpret_cast<nlmsghdr*>(req.bytes);
  h->nlmsg_len = NLMSG_LENGTH(sizeof(ifinfomsg));
  h->nlmsg_type = RTM_NEWLINK;
  h->nlmsg_flags = NLM_F_REQUEST | NLM_F_ACK;
  auto* ifi = static_cast<ifinfomsg*>(NLMSG_DATA(h));
  ifi->ifi_family = AF_UNSPEC;
  ifi->ifi_index = ifindex;
  // IFLA_LINKINFO { IFLA_INFO_KIND "can", IFLA_INFO_DATA { IFLA_CAN_RESTART 1 } }
  const std::uint32_t one = 1;
  rtattr* info = append(h, sizeof(req.bytes), IFLA_LINKINFO | NLA_F_NESTED, nullptr, 0);
  if (info == nullptr || append(h, sizeof(req.bytes), IFLA_INFO_KIND, "can", 4) == nullptr) return EMSGSIZE;
  rtattr* data = append(h, sizeof(req.bytes), IFLA_INFO_DATA | NLA_F_NESTED, nullptr, 0);
  if (data == nullptr || append(h, sizeof(req.bytes), IFLA_CAN_RESTART, &one, sizeof(one)) == nullptr) return EMSGSIZE;
  close_nest(h, data);
  close_nest(h, info);
  Answer ans;
  const long n = transact(h, ans.bytes, sizeof(ans.bytes));
  if (n < 0) return static_cast<int>(-n);
  return error_of(reinterpret_cast<const nlmsghdr*>(ans.bytes), static_cast<std::size_t>(n));
}

const char* describe_link_setup(const CanLinkInfo& link, const char* interface_name, char* buffer, std::size_t size) {
  if (buffer == nullptr || size == 0 || !link.is_controller || link.restart_ms != 0) return nullptr;
  std::snprintf(buffer, size,
                "warning: %s has restart-ms 0: after a bus-off only this program's own restart request "
                "brings the controller back, and that needs CAP_NET_ADMIN; set "
                "`ip link set %s type can bitrate %u restart-ms 100` (README: the controller board)",
                interface_name, interface_name, static_cast<unsigned>(link.bitrate));
  return buffer;
}

}  // namespace cmpc::hal
