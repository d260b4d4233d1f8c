// The SocketCAN backend's edges that need no CAN interface, on any Linux machine (sanitised in the
// debug preset): failed opens name the interface and the reason, a closed bus refuses everything
// and counts it, filters are validated, the rtnetlink link description (can_link.hpp) is parsed
// from messages built here as the kernel's can_dev writes them and queried on the loopback
// interface, and the Linux clock sleeps to absolute deadlines.
#include <linux/can/netlink.h>
#include <linux/if_link.h>
#include <linux/netlink.h>
#include <linux/rtnetlink.h>
#include <net/if.h>

#include <cerrno>
#include <cstring>

#include "cmpc_hal/can_link.hpp"

#include "cmpc_hal/linux_clock.hpp"
#include "cmpc_hal/socketcan_bus.hpp"

#include <CppUTest/TestHarness.h>

using cmpc::hal::BusState;
using cmpc::hal::CanFilter;
using cmpc::hal::CanFrame;
using cmpc::hal::ReceiveResult;
using cmpc::hal::SendResult;
using cmpc::hal::SocketCanBus;
using cmpc::hal::SocketCanOpenStatus;
using cmpc::hal::TimestampedFrame;

TEST_GROUP(SocketCanHost){};

TEST(SocketCanHost, AFailedOpenIsOneLineNamingTheInterface) {
  auto r = SocketCanBus::open("cmpcnone0");
  // Without kernel CAN the socket fails first; with it, the interface is missing.
  CHECK_TRUE(r.status == SocketCanOpenStatus::NoCanSupport || r.status == SocketCanOpenStatus::NoSuchInterface);
  CHECK_FALSE(r.ok());
  CHECK_FALSE(r.bus.is_open());
  char line[160];
  cmpc::hal::describe(r, line, sizeof(line));
  CHECK(std::strstr(line, "cannot open CAN interface 'cmpcnone0': ") == line);
  CHECK(std::strstr(line, cmpc::hal::to_string(r.status)) != nullptr);
  CHECK(std::strchr(line, '\n') == nullptr);
  char tiny[8];
  cmpc::hal::describe(r, tiny, sizeof(tiny));  // truncated, still terminated
  LONGS_EQUAL(7, static_cast<long>(std::strlen(tiny)));
}

TEST(SocketCanHost, NamesThatCannotBeInterfacesAreRejectedBeforeTheKernel) {
  CHECK_TRUE(SocketCanBus::open("").status == SocketCanOpenStatus::BadName);
  CHECK_TRUE(SocketCanBus::open(nullptr).status == SocketCanOpenStatus::BadName);
  CHECK_TRUE(SocketCanBus::open("sixteen_chars_xx").status == SocketCanOpenStatus::BadName);  // IFNAMSIZ - 1 max
}

TEST(SocketCanHost, AClosedBusRefusesAndCountsEverything) {
  SocketCanBus bus;
  CHECK_TRUE(bus.state() == BusState::Down);
  CanFrame f;
  f.id = 0x10;
  f.dlc = 1;
  CHECK_TRUE(bus.send(f) == SendResult::Error);
  TimestampedFrame out;
  CHECK_TRUE(bus.receive(out) == ReceiveResult::Error);
  TimestampedFrame buf[4];
  UNSIGNED_LONGS_EQUAL(0, bus.drain(buf, 4));
  CHECK_FALSE(bus.recover());
  UNSIGNED_LONGS_EQUAL(1, bus.stats().tx_rejected);
  UNSIGNED_LONGS_EQUAL(2, bus.stats().rx_errors);
  UNSIGNED_LONGS_EQUAL(0, bus.stats().frames_out);
  SocketCanBus moved(static_cast<SocketCanBus&&>(bus));
  CHECK_FALSE(moved.is_open());
  UNSIGNED_LONGS_EQUAL(1, moved.stats().tx_rejected);
}

TEST(SocketCanHost, FiltersOutsideTheirIdentifierWidthAreRejected) {
  SocketCanBus bus;
  const CanFilter standard_ok = {0x7FF, 0x7FF, false};
  const CanFilter standard_too_wide = {0x800, 0x7FF, false};
  const CanFilter mask_too_wide = {0x1, 0xFFF, false};
  const CanFilter extended_ok = {0x1FFFFFFF, 0x1FFFFFFF, true};
  const CanFilter extended_too_wide = {0x20000000, 0x1FFFFFFF, true};
  CHECK_TRUE(bus.set_filters(&standard_ok, 1));
  CHECK_FALSE(bus.set_filters(&standard_too_wide, 1));
  CHECK_FALSE(bus.set_filters(&mask_too_wide, 1));
  CHECK_TRUE(bus.set_filters(&extended_ok, 1));
  CHECK_FALSE(bus.set_filters(&extended_too_wide, 1));
  CHECK_FALSE(bus.set_filters(nullptr, 2));
  CHECK_TRUE(bus.set_filters(nullptr, 0));
}

namespace {

// An RTM_NEWLINK message as the kernel sends it for a link, built attribute by attribute.
struct LinkMessage {
  alignas(nlmsghdr) unsigned char bytes[1024] = {};
  nlmsghdr* h() { return reinterpret_cast<nlmsghdr*>(bytes); }
  explicit LinkMessage(unsigned flags) {
    h()->nlmsg_len = NLMSG_LENGTH(sizeof(ifinfomsg));
    h()->nlmsg_type = RTM_NEWLINK;
    static_cast<ifinfomsg*>(NLMSG_DATA(h()))->ifi_flags = flags;
  }
  rtattr* add(unsigned short type, const void* data, std::size_t size) {
    auto* a = reinterpret_cast<rtattr*>(bytes + NLMSG_ALIGN(h()->nlmsg_len));
    a->rta_type = type;
    a->rta_len = static_cast<unsigned short>(RTA_LENGTH(size));
    if (size > 0) std::memcpy(RTA_DATA(a), data, size);
    h()->nlmsg_len = static_cast<std::uint32_t>(NLMSG_ALIGN(h()->nlmsg_len) + RTA_ALIGN(a->rta_len));
    return a;
  }
  void end(rtattr* nest) {
    nest->rta_len = static_cast<unsigned short>(bytes + h()->nlmsg_len - reinterpret_cast<unsigned char*>(nest));
  }
  std::size_t size() { return h()->nlmsg_len; }
};

LinkMessage can_link(unsigned flags, std::uint32_t state, std::uint32_t restart_ms, std::uint16_t tec, std::uint16_t rec) {
  LinkMessage m(flags);
  const std::uint32_t qlen = 10;
  m.add(IFLA_TXQLEN, &qlen, sizeof(qlen));
  rtattr* info = m.add(IFLA_LINKINFO | NLA_F_NESTED, nullptr, 0);
  m.add(IFLA_INFO_KIND, "can", 4);
  rtattr* data = m.add(IFLA_INFO_DATA | NLA_F_NESTED, nullptr, 0);
  can_bittiming bt{};
  bt.bitrate = 1000000;
  m.add(IFLA_CAN_BITTIMING, &bt, sizeof(bt));
  m.add(IFLA_CAN_STATE, &state, sizeof(state));
  m.add(IFLA_CAN_RESTART_MS, &restart_ms, sizeof(restart_ms));
  const can_berr_counter berr{tec, rec};
  m.add(IFLA_CAN_BERR_COUNTER, &berr, sizeof(berr));
  m.end(data);
  m.end(info);
  return m;
}

}  // namespace

TEST_GROUP(CanLinkHost){};

TEST(CanLinkHost, AControllersLinkGivesItsStateBitRateRestartAndCounters) {
  using cmpc::hal::CanLinkInfo;
  struct Case {
    std::uint32_t kernel_state;
    BusState state;
  };
  const Case cases[] = {{CAN_STATE_ERROR_ACTIVE, BusState::Active}, {CAN_STATE_ERROR_WARNING, BusState::Warning},
                        {CAN_STATE_ERROR_PASSIVE, BusState::Passive}, {CAN_STATE_BUS_OFF, BusState::BusOff},
                        {CAN_STATE_STOPPED, BusState::Down}, {CAN_STATE_SLEEPING, BusState::Down}};
  for (const Case& c : cases) {
    LinkMessage m = can_link(IFF_UP, c.kernel_state, 100, 136, 5);
    CanLinkInfo info;
    CHECK_TRUE(cmpc::hal::parse_can_link(m.bytes, m.size(), info));
    CHECK_TRUE(info.up);
    CHECK_TRUE(info.is_controller);
    STRCMP_EQUAL("can", info.kind);
    CHECK_TRUE(info.has_state);
    CHECK_TRUE(info.state == c.state);
    UNSIGNED_LONGS_EQUAL(1000000, info.bitrate);
    UNSIGNED_LONGS_EQUAL(100, info.restart_ms);
    CHECK_TRUE(info.has_error_counters);
    UNSIGNED_LONGS_EQUAL(136, info.tx_errors);
    UNSIGNED_LONGS_EQUAL(5, info.rx_errors);
    UNSIGNED_LONGS_EQUAL(10, info.txqueuelen);
  }
  LinkMessage down = can_link(0, CAN_STATE_ERROR_ACTIVE, 0, 0, 0);
  CanLinkInfo info;
  CHECK_TRUE(cmpc::hal::parse_can_link(down.bytes, down.size(), info));
  CHECK_FALSE(info.up);
  CHECK_TRUE(info.state == BusState::Down);  // a link that is down is down, whatever the controller said
}

TEST(CanLinkHost, LinksWithoutAControllerAndBrokenMessagesAreToldApart) {
  cmpc::hal::CanLinkInfo info;
  LinkMessage vcan(IFF_UP);
  rtattr* li = vcan.add(IFLA_LINKINFO | NLA_F_NESTED, nullptr, 0);
  vcan.add(IFLA_INFO_KIND, "vcan", 5);
  vcan.end(li);
  CHECK_TRUE(cmpc::hal::parse_can_link(vcan.bytes, vcan.size(), info));
  CHECK_FALSE(info.is_controller);
  STRCMP_EQUAL("vcan", info.kind);
  CHECK_FALSE(info.has_state);
  LinkMessage m = can_link(IFF_UP, CAN_STATE_BUS_OFF, 0, 0, 0);
  CHECK_FALSE(cmpc::hal::parse_can_link(m.bytes, 10, info));  // shorter than its header
  CHECK_FALSE(info.is_controller);
  m.h()->nlmsg_type = RTM_DELLINK;
  CHECK_FALSE(cmpc::hal::parse_can_link(m.bytes, m.size(), info));
  CHECK_FALSE(cmpc::hal::parse_can_link(nullptr, 64, info));
  // A kind longer than the field is cut, never overrun.
  LinkMessage longkind(IFF_UP);
  li = longkind.add(IFLA_LINKINFO, nullptr, 0);
  longkind.add(IFLA_INFO_KIND, "a-kind-longer-than-sixteen", 27);
  longkind.end(li);
  CHECK_TRUE(cmpc::hal::parse_can_link(longkind.bytes, longkind.size(), info));
  UNSIGNED_LONGS_EQUAL(15, std::strlen(info.kind));
}

TEST(CanLinkHost, TheKernelDescribesTheLoopbackAsNoController) {
  const unsigned lo = if_nametoindex("lo");
  CHECK(lo > 0);
  cmpc::hal::CanLinkInfo info;
  LONGS_EQUAL(0, cmpc::hal::query_can_link(static_cast<int>(lo), info));
  CHECK_TRUE(info.up);
  CHECK_FALSE(info.is_controller);
  LONGS_EQUAL(ENODEV, cmpc::hal::query_can_link(0, info));
  CHECK(cmpc::hal::query_can_link(0x7FFFFF00, info) != 0);  // no such link: the kernel's ENODEV
  // A restart of something that is not a CAN controller is refused (EPERM without CAP_NET_ADMIN).
  const int err = cmpc::hal::restart_can_link(static_cast<int>(lo));
  CHECK(err == EOPNOTSUPP || err == EPERM || err == EINVAL);
  LONGS_EQUAL(ENODEV, cmpc::hal::restart_can_link(-1));
}

TEST(CanLinkHost, OnlyAControllerWithoutRestartMsIsWarnedAbout) {
  cmpc::hal::CanLinkInfo info;
  char line[256];
  POINTERS_EQUAL(nullptr, cmpc::hal::describe_link_setup(info, "vcan0", line, sizeof(line)));  // no controller
  info.is_controller = true;
  info.restart_ms = 100;
  POINTERS_EQUAL(nullptr, cmpc::hal::describe_link_setup(info, "can0", line, sizeof(line)));
  info.restart_ms = 0;
  info.bitrate = 1000000;
  const char* w = cmpc::hal::describe_link_setup(info, "can0", line, sizeof(line));
  CHECK(w != nullptr);
  CHECK(std::strstr(w, "warning: can0 has restart-ms 0") == w);
  CHECK(std::strstr(w, "ip link set can0 type can bitrate 1000000 restart-ms 100") != nullptr);
  CHECK(std::strchr(w, '\n') == nullptr);
}

TEST_GROUP(LinuxClockHost){};

TEST(LinuxClockHost, NeverGoesBackAndSleepsToAbsoluteDeadlines) {
  cmpc::hal::LinuxMonotonicClock clock;
  std::int64_t previous = clock.now_ns();
  for (int i = 0; i < 1000; ++i) {
    const std::int64_t now = clock.now_ns();
    CHECK(now >= previous);
    previous = now;
  }
  const std::int64_t deadline = clock.now_ns() + 2000000;  // 2 ms
  CHECK_TRUE(clock.sleep_until(deadline));
  CHECK(clock.now_ns() >= deadline);
  const std::int64_t before = clock.now_ns();
  CHECK_TRUE(clock.sleep_until(before - 1000000000));  // passed: returns at once
  CHECK(clock.now_ns() - before < 100000000);
  CHECK_TRUE(clock.sleep_until(-5));
}
