// The SocketCAN backend on a real kernel CAN stack (vcan), run inside the test VM or natively on a
// machine with vcan and CAP_NET_ADMIN. The interface comes from CMPC_VCAN_IF (default vcan0); the
// tests change its flags and txqueuelen themselves (ioctl), so no `ip` binary is needed.
//
// Timing tolerances: kernel stamps are taken at arrival; the frames are read >= 30 ms later, so a
// stamp within 10 ms of the send and 30 ms before the read proves it is not the read time. Gaps
// are checked to +-5 ms below and +200 ms above (an emulated CPU oversleeps, never undersleeps).
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <thread>

#include <ctime>

#include "cmpc_hal/linux_clock.hpp"
#include "cmpc_hal/protocol_filters.hpp"
#include "cmpc_hal/socketcan_bus.hpp"

#include <CppUTest/TestHarness.h>

namespace {

using cmpc::hal::BusState;
using cmpc::hal::CanFilter;
using cmpc::hal::CanFrame;
using cmpc::hal::LinuxMonotonicClock;
using cmpc::hal::ReceiveResult;
using cmpc::hal::SendResult;
using cmpc::hal::SocketCanBus;
using cmpc::hal::SocketCanConfig;
using cmpc::hal::SocketCanOpenStatus;
using cmpc::hal::TimestampedFrame;

constexpr std::int64_t kMs = 1000000;

const char* iface() {
  const char* n = std::getenv("CMPC_VCAN_IF");
  return (n != nullptr && n[0] != '\0') ? n : "vcan0";
}

// The name again, for code outside this namespace (<net/if.h> declares a struct iface).
const char* interface_name() { return iface(); }

SocketCanBus open_bus(const SocketCanConfig& config = {}) {
  auto r = SocketCanBus::open(iface(), config);
  if (!r.ok()) {
    char line[160];
    FAIL(cmpc::hal::describe(r, line, sizeof(line)));
  }
  return static_cast<SocketCanBus&&>(r.bus);
}

// Interface flags and queue length through plain ioctls (needs CAP_NET_ADMIN).
bool set_link_up(bool up) {
  const int fd = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return false;
  ifreq ifr{};
  std::snprintf(ifr.ifr_name, sizeof(ifr.ifr_name), "%s", iface());
  bool ok = ioctl(fd, SIOCGIFFLAGS, &ifr) == 0;
  if (ok) {
    ifr.ifr_flags = static_cast<short>(up ? (ifr.ifr_flags | IFF_UP) : (ifr.ifr_flags & ~IFF_UP));
    ok = ioctl(fd, SIOCSIFFLAGS, &ifr) == 0;
  }
  close(fd);
  return ok;
}

bool set_txqueuelen(int len) {
  const int fd = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return false;
  ifreq ifr{};
  std::snprintf(ifr.ifr_name, sizeof(ifr.ifr_name), "%s", iface());
  ifr.ifr_qlen = len;
  const bool ok = ioctl(fd, SIOCSIFTXQLEN, &ifr) == 0;
  close(fd);
  return ok;
}

CanFrame make_frame(std::uint32_t id, std::uint8_t dlc, std::uint8_t seed, std::uint8_t flags = 0) {
  CanFrame f;
  f.id = id;
  f.dlc = dlc;
  f.flags = flags;
  for (std::uint8_t i = 0; i < dlc; ++i) f.data[i] = static_cast<std::uint8_t>(seed + 17 * i);
  return f;
}

void check_same(const CanFrame& a, const CanFrame& b) {
  UNSIGNED_LONGS_EQUAL(a.id, b.id);
  UNSIGNED_LONGS_EQUAL(a.dlc, b.dlc);
  UNSIGNED_LONGS_EQUAL(a.flags, b.flags);
  if (!a.remote()) MEMCMP_EQUAL(a.data, b.data, a.dlc);
}

// Polls receive() until a frame arrives or `timeout_ns` passes (vcan delivers in a softirq).
ReceiveResult receive_within(SocketCanBus& bus, TimestampedFrame& out, std::int64_t timeout_ns) {
  LinuxMonotonicClock clock;
  const std::int64_t end = clock.now_ns() + timeout_ns;
  for (;;) {
    const ReceiveResult r = bus.receive(out);
    if (r != ReceiveResult::Empty || clock.now_ns() > end) return r;
    usleep(200);
  }
}

// Error frames as a controller driver would report them: raw CAN_ERR_FLAG frames on the vcan,
// which the kernel delivers to sockets whose error mask matches.
void inject_error_frame(std::uint32_t err_class, std::uint8_t ctrl, std::uint8_t tec = 0, std::uint8_t rec = 0) {
  const int fd = socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
  CHECK(fd >= 0);
  ifreq ifr{};
  std::snprintf(ifr.ifr_name, sizeof(ifr.ifr_name), "%s", iface());
  CHECK(ioctl(fd, SIOCGIFINDEX, &ifr) == 0);
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifr.ifr_ifindex;
  CHECK(bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) == 0);
  can_frame k{};
  k.can_id = CAN_ERR_FLAG | err_class;
  k.can_dlc = CAN_ERR_DLC;
  k.data[1] = ctrl;
  k.data[6] = tec;
  k.data[7] = rec;
  LONGS_EQUAL(static_cast<long>(sizeof(k)), static_cast<long>(write(fd, &k, sizeof(k))));
  close(fd);
}

}  // namespace

TEST_GROUP(SocketCanVcan) {
  void setup() override {
    CHECK_TRUE(set_link_up(true));
    CHECK_TRUE(set_txqueuelen(10));
  }
  void teardown() override {
    (void)set_link_up(true);
    (void)set_txqueuelen(10);
  }
};

TEST(SocketCanVcan, OpeningAMissingInterfaceNamesIt) {
  auto r = SocketCanBus::open("vcan_missing");
  CHECK_TRUE(r.status == SocketCanOpenStatus::NoSuchInterface);
  CHECK_FALSE(r.bus.is_open());
  char line[160];
  cmpc::hal::describe(r, line, sizeof(line));
  CHECK(std::strstr(line, "'vcan_missing'") != nullptr);
  CHECK(std::strstr(line, "no such interface") != nullptr);
  auto too_long = SocketCanBus::open("an_interface_name_too_long");
  CHECK_TRUE(too_long.status == SocketCanOpenStatus::BadName);
  auto empty = SocketCanBus::open("");
  CHECK_TRUE(empty.status == SocketCanOpenStatus::BadName);
}

TEST(SocketCanVcan, FramesTravelBetweenTwoSocketsUnchanged) {
  SocketCanBus tx = open_bus();
  SocketCanBus rx = open_bus();
  CHECK_TRUE(tx.state() == BusState::Active);
  const CanFrame frames[] = {
      make_frame(0x123, 8, 1), make_frame(0x7FF, 0, 2), make_frame(0x1ABCDEF, 5, 3, CanFrame::kExtended),
      make_frame(0x42, 3, 4, CanFrame::kRemote), make_frame(0x0, 1, 5)};
  for (const CanFrame& f : frames) CHECK_TRUE(tx.send(f) == SendResult::Sent);
  for (const CanFrame& f : frames) {
    TimestampedFrame got;
    CHECK_TRUE(receive_within(rx, got, 500 * kMs) == ReceiveResult::Frame);
    check_same(f, got.frame);
  }
  TimestampedFrame extra;
  CHECK_TRUE(rx.receive(extra) == ReceiveResult::Empty);
  // The sender does not hear itself by default (CAN_RAW_RECV_OWN_MSGS off).
  CHECK_TRUE(tx.receive(extra) == ReceiveResult::Empty);
  UNSIGNED_LONGS_EQUAL(5, tx.stats().frames_out);
  UNSIGNED_LONGS_EQUAL(5, rx.stats().frames_in);
  // Malformed frames never reach the kernel.
  CHECK_TRUE(tx.send(make_frame(0x800, 1, 0)) == SendResult::Error);
  CHECK_TRUE(tx.send(make_frame(0x1, 9, 0)) == SendResult::Error);
  CHECK_TRUE(tx.send(make_frame(0x1, 1, 0, CanFrame::kError)) == SendResult::Error);
  UNSIGNED_LONGS_EQUAL(3, tx.stats().tx_rejected);
}

TEST(SocketCanVcan, ReceiveFiltersPassOnlyTheirIdentifiers) {
  SocketCanBus tx = open_bus();
  SocketCanBus rx = open_bus();
  const CanFilter filters[] = {{0x100, 0x7F0, false}, {0x18FF0000, 0x1FFF0000, true}};
  CHECK_TRUE(rx.set_filters(filters, 2));
  const CanFrame sent[] = {make_frame(0x105, 2, 1),                        // passes filter 0
                           make_frame(0x205, 2, 2),                        // no
                           make_frame(0x105, 2, 3, CanFrame::kExtended),   // width differs: no
                           make_frame(0x18FF1234, 4, 4, CanFrame::kExtended),  // passes filter 1
                           make_frame(0x10F, 1, 5)};                       // passes filter 0
  for (const CanFrame& f : sent) CHECK_TRUE(tx.send(f) == SendResult::Sent);
  const int expected[] = {0, 3, 4};
  for (int i : expected) {
    TimestampedFrame got;
    CHECK_TRUE(receive_within(rx, got, 500 * kMs) == ReceiveResult::Frame);
    check_same(sent[i], got.frame);
  }
  usleep(20000);
  TimestampedFrame none;
  CHECK_TRUE(rx.receive(none) == ReceiveResult::Empty);
  // Rejected filter sets leave the previous ones in place.
  const CanFilter bad = {0x800, 0x7FF, false};
  CHECK_FALSE(rx.set_filters(&bad, 1));
  CanFilter many[SocketCanBus::kMaxFilters + 1] = {};
  CHECK_FALSE(rx.set_filters(many, SocketCanBus::kMaxFilters + 1));
  CHECK_TRUE(tx.send(make_frame(0x205, 1, 6)) == SendResult::Sent);
  usleep(20000);
  CHECK_TRUE(rx.receive(none) == ReceiveResult::Empty);
  // No filters: everything.
  CHECK_TRUE(rx.set_filters(nullptr, 0));
  CHECK_TRUE(tx.send(make_frame(0x205, 1, 7)) == SendResult::Sent);
  CHECK_TRUE(receive_within(rx, none, 500 * kMs) == ReceiveResult::Frame);
  UNSIGNED_LONGS_EQUAL(0x205, none.frame.id);
}

TEST(SocketCanVcan, ReceiveTimesAreKernelArrivalTimesOnTheMonotonicClock) {
  LinuxMonotonicClock clock;
  SocketCanBus tx = open_bus();
  SocketCanBus rx = open_bus();
  const std::int64_t t_send1 = clock.now_ns();
  CHECK_TRUE(tx.send(make_frame(0x10, 1, 1)) == SendResult::Sent);
  CHECK_TRUE(clock.sleep_until(t_send1 + 20 * kMs));
  const std::int64_t t_send2 = clock.now_ns();
  CHECK_TRUE(tx.send(make_frame(0x11, 1, 2)) == SendResult::Sent);
  CHECK_TRUE(clock.sleep_until(t_send2 + 30 * kMs));
  TimestampedFrame got[4];
  const std::size_t n = rx.drain(got, 4);
  const std::int64_t t_read = clock.now_ns();
  UNSIGNED_LONGS_EQUAL(2, n);
  std::printf("\n  rx stamps: first %lld ns after send, second %lld ns after send, read %lld ns after "
              "the second\n",
              static_cast<long long>(got[0].rx_time_ns - t_send1),
              static_cast<long long>(got[1].rx_time_ns - t_send2),
              static_cast<long long>(t_read - got[1].rx_time_ns));
  CHECK(got[0].rx_time_ns >= t_send1 - 1 * kMs);  // offset sampling error: well under 1 ms
  CHECK(got[0].rx_time_ns <= t_send1 + 10 * kMs);
  CHECK(got[1].rx_time_ns >= t_send2 - 1 * kMs);
  CHECK(got[1].rx_time_ns <= t_send2 + 10 * kMs);
  CHECK(t_read - got[1].rx_time_ns >= 25 * kMs);
  const std::int64_t gap = got[1].rx_time_ns - got[0].rx_time_ns;
  CHECK(gap >= 15 * kMs && gap <= 220 * kMs);
}

TEST(SocketCanVcan, DrainIsNonBlockingAndStopsAtItsBudget) {
  LinuxMonotonicClock clock;
  SocketCanConfig config;
  config.read_budget = 10;
  SocketCanBus tx = open_bus();
  SocketCanBus rx = open_bus(config);
  TimestampedFrame buf[64];
  const std::int64_t t0 = clock.now_ns();
  UNSIGNED_LONGS_EQUAL(0, rx.drain(buf, 64));  // empty socket: returns at once
  TimestampedFrame one;
  CHECK_TRUE(rx.receive(one) == ReceiveResult::Empty);
  CHECK(clock.now_ns() - t0 < 50 * kMs);
  for (std::uint32_t i = 0; i < 25; ++i) CHECK_TRUE(tx.send(make_frame(0x100 + i, 1, 0)) == SendResult::Sent);
  usleep(20000);
  std::size_t counts[4];
  std::uint32_t next_id = 0x100;
  for (std::size_t& c : counts) {
    c = rx.drain(buf, 64);
    for (std::size_t i = 0; i < c; ++i) UNSIGNED_LONGS_EQUAL(next_id++, buf[i].frame.id);  // oldest first
  }
  UNSIGNED_LONGS_EQUAL(10, counts[0]);
  UNSIGNED_LONGS_EQUAL(10, counts[1]);
  UNSIGNED_LONGS_EQUAL(5, counts[2]);
  UNSIGNED_LONGS_EQUAL(0, counts[3]);
  UNSIGNED_LONGS_EQUAL(2, rx.budget_exhausted());
  UNSIGNED_LONGS_EQUAL(25, rx.stats().frames_in);
  // The capacity bounds a drain as well as the budget does.
  CHECK_TRUE(tx.send(make_frame(0x200, 1, 0)) == SendResult::Sent);
  CHECK_TRUE(tx.send(make_frame(0x201, 1, 0)) == SendResult::Sent);
  usleep(20000);
  UNSIGNED_LONGS_EQUAL(1, rx.drain(buf, 1));
  UNSIGNED_LONGS_EQUAL(1, rx.drain(buf, 64));
}

TEST(SocketCanVcan, ReceiveQueueOverflowIsCountedNotHidden) {
  SocketCanConfig small;
  small.rcvbuf_bytes = 1;  // the kernel raises it to its minimum: a few frames
  SocketCanBus tx = open_bus();
  SocketCanBus rx = open_bus(small);
  std::uint64_t sent = 0;
  for (int i = 0; i < 500; ++i) {
    if (tx.send(make_frame(0x300, 8, static_cast<std::uint8_t>(i))) == SendResult::Sent) ++sent;
    else usleep(100);
  }
  usleep(20000);
  TimestampedFrame buf[64];
  while (rx.drain(buf, 64) > 0) {
  }
  // The kernel reports drops with the next frame it queues: one more frame brings the count.
  CHECK_TRUE(tx.send(make_frame(0x301, 1, 0)) == SendResult::Sent);
  ++sent;
  CHECK_TRUE(receive_within(rx, buf[0], 500 * kMs) == ReceiveResult::Frame);
  std::printf("\n  rcvbuf minimum: sent %llu, received %llu, overflow %llu\n",
              static_cast<unsigned long long>(sent), static_cast<unsigned long long>(rx.stats().frames_in),
              static_cast<unsigned long long>(rx.stats().rx_overflows));
  CHECK(rx.stats().rx_overflows > 0);
  UNSIGNED_LONGS_EQUAL(sent, rx.stats().frames_in + rx.stats().rx_overflows);
}

TEST(SocketCanVcan, SendsUnderATinyQueueAreSentOrQueueFullAndNeverLost) {
  CHECK_TRUE(set_txqueuelen(1));
  SocketCanConfig tiny_tx;
  tiny_tx.sndbuf_bytes = 1;  // the kernel's minimum send buffer
  SocketCanBus tx = open_bus(tiny_tx);
  SocketCanConfig big_rx;
  big_rx.rcvbuf_bytes = 4 * 1024 * 1024;
  SocketCanBus rx = open_bus(big_rx);
  constexpr int kAttempts = 20000;
  std::uint64_t sent = 0, full = 0, error = 0;
  TimestampedFrame buf[64];
  std::uint64_t received = 0;
  for (int i = 0; i < kAttempts; ++i) {
    switch (tx.send(make_frame(0x400, 8, static_cast<std::uint8_t>(i)))) {
      case SendResult::Sent: ++sent; break;
      case SendResult::QueueFull: ++full; break;
      case SendResult::Error: ++error; break;
    }
    if ((i & 63) == 0) received += rx.drain(buf, 64);
  }
  usleep(50000);
  for (std::size_t n = rx.drain(buf, 64); n > 0; n = rx.drain(buf, 64)) received += n;
  std::printf("\n  txqueuelen 1, minimum sndbuf: %d attempts, sent %llu, queue full %llu (errno %d), "
              "received %llu, rx overflow %llu\n",
              kAttempts, static_cast<unsigned long long>(sent), static_cast<unsigned long long>(full),
              tx.last_errno(), static_cast<unsigned long long>(received),
              static_cast<unsigned long long>(rx.stats().rx_overflows));
  UNSIGNED_LONGS_EQUAL(0, error);
  UNSIGNED_LONGS_EQUAL(sent, tx.stats().frames_out);
  UNSIGNED_LONGS_EQUAL(full, tx.stats().tx_rejected);
  UNSIGNED_LONGS_EQUAL(sent, received + rx.stats().rx_overflows);
  CHECK_TRUE(tx.state() == BusState::Active);
}

TEST(SocketCanVcan, InterfaceDownIsReportedAndRecovered) {
  SocketCanBus tx = open_bus();
  SocketCanBus rx = open_bus();
  CHECK_TRUE(tx.send(make_frame(0x500, 1, 1)) == SendResult::Sent);
  TimestampedFrame got;
  CHECK_TRUE(receive_within(rx, got, 500 * kMs) == ReceiveResult::Frame);

  CHECK_TRUE(set_link_up(false));
  // The kernel posts ENETDOWN to each bound socket: the next read reports it.
  CHECK_TRUE(rx.receive(got) == ReceiveResult::Error);
  CHECK_TRUE(rx.state() == BusState::Down);
  CHECK_TRUE(tx.send(make_frame(0x501, 1, 2)) == SendResult::Error);
  CHECK_TRUE(tx.state() == BusState::Down);
  CHECK_FALSE(tx.recover());  // still down
  CHECK_FALSE(rx.recover());
  CHECK(rx.stats().rx_errors >= 1);
  CHECK(tx.stats().tx_rejected >= 1);

  CHECK_TRUE(set_link_up(true));
  CHECK_TRUE(tx.recover());
  CHECK_TRUE(rx.recover());
  CHECK_TRUE(tx.state() == BusState::Active);
  UNSIGNED_LONGS_EQUAL(1, tx.stats().recoveries);
  CHECK_TRUE(tx.send(make_frame(0x502, 2, 3)) == SendResult::Sent);
  CHECK_TRUE(receive_within(rx, got, 500 * kMs) == ReceiveResult::Frame);
  UNSIGNED_LONGS_EQUAL(0x502, got.frame.id);
}

// A 200 Hz send/drain loop while another thread takes the link down for 100 ms: the loop sees
// Down, keeps calling recover() and gets traffic back without being restarted.
TEST(SocketCanVcan, ALinkDroppedUnderARunningLoopIsRecoveredInTheLoop) {
  LinuxMonotonicClock clock;
  SocketCanBus tx = open_bus();
  SocketCanBus rx = open_bus();
  bool toggled = false;
  std::thread admin([&toggled] {
    usleep(100000);
    bool ok = set_link_up(false);
    usleep(100000);
    ok = set_link_up(true) && ok;
    toggled = ok;
  });
  const std::int64_t start = clock.now_ns();
  int ticks_down = 0;
  std::uint64_t received_after_recovery = 0;
  TimestampedFrame buf[16];
  for (int k = 1; k <= 120; ++k) {  // 600 ms
    if (tx.state() == BusState::Down) (void)tx.recover();
    if (rx.state() == BusState::Down) (void)rx.recover();
    if (tx.state() == BusState::Down || rx.state() == BusState::Down) ++ticks_down;
    (void)tx.send(make_frame(0x600, 2, static_cast<std::uint8_t>(k)));
    const std::size_t n = rx.drain(buf, 16);
    if (rx.stats().recoveries > 0) received_after_recovery += n;
    (void)clock.sleep_until(start + k * 5 * kMs);
  }
  admin.join();
  CHECK_TRUE(toggled);
  std::printf("\n  link dropped under the loop: %d of 120 ticks down, recoveries tx %llu rx %llu\n", ticks_down,
              static_cast<unsigned long long>(tx.stats().recoveries),
              static_cast<unsigned long long>(rx.stats().recoveries));
  CHECK(ticks_down > 0);
  CHECK(tx.stats().recoveries >= 1);
  CHECK(rx.stats().recoveries >= 1);
  CHECK_TRUE(tx.state() == BusState::Active);
  CHECK_TRUE(rx.state() == BusState::Active);
  CHECK(received_after_recovery > 10);
}

TEST(SocketCanVcan, AnInterfaceOpenedWhileDownComesInWhenUp) {
  CHECK_TRUE(set_link_up(false));
  SocketCanBus bus = open_bus();
  CHECK_TRUE(bus.state() == BusState::Down);
  CHECK_TRUE(bus.send(make_frame(0x1, 0, 0)) == SendResult::Error);
  CHECK_FALSE(bus.recover());
  CHECK_TRUE(set_link_up(true));
  CHECK_TRUE(bus.recover());
  CHECK_TRUE(bus.send(make_frame(0x1, 0, 0)) == SendResult::Sent);
}

TEST(SocketCanVcan, ErrorFramesBecomeCountersAndTheBusOffState) {
  SocketCanBus bus = open_bus();
  TimestampedFrame got;
  inject_error_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_TX_PASSIVE);
  usleep(20000);
  CHECK_TRUE(bus.receive(got) == ReceiveResult::Empty);  // consumed, never returned as data
  CHECK_TRUE(bus.state() == BusState::Passive);
  inject_error_frame(CAN_ERR_BUSOFF, 0);
  usleep(20000);
  CHECK_TRUE(bus.receive(got) == ReceiveResult::Empty);
  CHECK_TRUE(bus.state() == BusState::BusOff);
  UNSIGNED_LONGS_EQUAL(1, bus.stats().bus_off_events);
  UNSIGNED_LONGS_EQUAL(2, bus.stats().error_frames);
  CHECK_TRUE(bus.send(make_frame(0x1, 0, 0)) == SendResult::Error);
  CHECK_FALSE(bus.recover());  // only the controller's restart brings it back
  inject_error_frame(CAN_ERR_RESTARTED, 0);
  usleep(20000);
  CHECK_TRUE(bus.receive(got) == ReceiveResult::Empty);
  CHECK_TRUE(bus.state() == BusState::Active);
  UNSIGNED_LONGS_EQUAL(3, bus.stats().error_frames);
  inject_error_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_RX_OVERFLOW);
  usleep(20000);
  CHECK_TRUE(bus.receive(got) == ReceiveResult::Empty);
  UNSIGNED_LONGS_EQUAL(1, bus.stats().rx_overflows);
  CHECK_TRUE(bus.send(make_frame(0x1, 0, 0)) == SendResult::Sent);
}

TEST(SocketCanVcan, WarningAndPassiveComeAndGoWithTheControllersCounters) {
  SocketCanBus bus = open_bus();
  TimestampedFrame got;
  // As can_dev's can_change_state() reports each step, the counters in data[6..7] (CAN_ERR_CNT).
  inject_error_frame(CAN_ERR_CRTL | CAN_ERR_CNT, CAN_ERR_CRTL_TX_WARNING, 96, 3);
  usleep(20000);
  CHECK_TRUE(bus.receive(got) == ReceiveResult::Empty);
  CHECK_TRUE(bus.state() == BusState::Warning);
  UNSIGNED_LONGS_EQUAL(96, bus.stats().tx_error_counter);
  UNSIGNED_LONGS_EQUAL(3, bus.stats().rx_error_counter);
  CHECK_TRUE(bus.send(make_frame(0x1, 0, 0)) == SendResult::Sent);  // still error-active
  inject_error_frame(CAN_ERR_CRTL | CAN_ERR_CNT, CAN_ERR_CRTL_TX_PASSIVE | CAN_ERR_CRTL_RX_WARNING, 128, 100);
  usleep(20000);
  CHECK_TRUE(bus.receive(got) == ReceiveResult::Empty);
  CHECK_TRUE(bus.state() == BusState::Passive);
  UNSIGNED_LONGS_EQUAL(128, bus.stats().tx_error_counter);
  CHECK_TRUE(bus.send(make_frame(0x1, 0, 0)) == SendResult::Sent);  // error-passive still sends
  CHECK_TRUE(bus.recover());                                          // on the bus: nothing to do
  // A protocol error with counters but no state change updates only the counters.
  inject_error_frame(CAN_ERR_PROT | CAN_ERR_CNT, 0, 120, 90);
  usleep(20000);
  CHECK_TRUE(bus.receive(got) == ReceiveResult::Empty);
  CHECK_TRUE(bus.state() == BusState::Passive);
  UNSIGNED_LONGS_EQUAL(120, bus.stats().tx_error_counter);
  // Down through warning to active, as the counters fall.
  inject_error_frame(CAN_ERR_CRTL | CAN_ERR_CNT, CAN_ERR_CRTL_TX_WARNING, 110, 0);
  inject_error_frame(CAN_ERR_CRTL | CAN_ERR_CNT, CAN_ERR_CRTL_ACTIVE, 90, 0);
  usleep(20000);
  CHECK_TRUE(bus.receive(got) == ReceiveResult::Empty);
  CHECK_TRUE(bus.state() == BusState::Active);
  UNSIGNED_LONGS_EQUAL(90, bus.stats().tx_error_counter);
  UNSIGNED_LONGS_EQUAL(2, bus.stats().warning_events);
  UNSIGNED_LONGS_EQUAL(1, bus.stats().passive_events);
  UNSIGNED_LONGS_EQUAL(5, bus.stats().error_frames);
  UNSIGNED_LONGS_EQUAL(0, bus.stats().bus_off_events);
}

TEST(SocketCanVcan, ABusOffWithoutAControllerEndsOnlyWithTheRestartFrame) {
  SocketCanBus bus = open_bus();
  // vcan: the kernel describes a link without a controller; nothing to read back or restart.
  CHECK_TRUE(bus.refresh_link());
  CHECK_FALSE(bus.link().is_controller);
  STRCMP_EQUAL("vcan", bus.link().kind);
  char line[256];
  POINTERS_EQUAL(nullptr, cmpc::hal::describe_link_setup(bus.link(), interface_name(), line, sizeof(line)));
  inject_error_frame(CAN_ERR_BUSOFF, 0);
  usleep(20000);
  TimestampedFrame got;
  CHECK_TRUE(bus.receive(got) == ReceiveResult::Empty);
  CHECK_TRUE(bus.state() == BusState::BusOff);
  for (int i = 0; i < 3; ++i) CHECK_FALSE(bus.recover());
  UNSIGNED_LONGS_EQUAL(0, bus.restart_requests());  // no controller: never asked
  CHECK_TRUE(bus.state() == BusState::BusOff);
  inject_error_frame(CAN_ERR_RESTARTED, 0);
  usleep(20000);
  CHECK_TRUE(bus.receive(got) == ReceiveResult::Empty);
  CHECK_TRUE(bus.state() == BusState::Active);
}

TEST(SocketCanVcan, TheControllersFiltersPassOnlyTheProtocolsMessagesToIt) {
  SocketCanBus tx = open_bus();
  SocketCanConfig big;
  big.rcvbuf_bytes = 1 << 20;  // every identifier once: nothing may drop for want of room
  SocketCanBus rx = open_bus(big);
  cmpc::proto::ProtocolConfig pc;
  CanFilter filters[SocketCanBus::kMaxFilters];
  std::size_t n = 0;
  CHECK_TRUE(cmpc::proto::receive_filters(pc, cmpc::proto::kControllerNode, filters, SocketCanBus::kMaxFilters, n));
  CHECK_TRUE(rx.set_filters(filters, n));
  for (std::uint32_t id = 0; id <= CanFrame::kStandardIdMask; ++id) {
    while (tx.send(make_frame(id, 8, static_cast<std::uint8_t>(id))) == SendResult::QueueFull) usleep(100);
  }
  CHECK_TRUE(tx.send(make_frame(0x108, 8, 0, CanFrame::kExtended)) == SendResult::Sent);  // extended: never ours
  usleep(50000);
  std::uint32_t ids[16] = {};
  std::size_t got = 0;
  TimestampedFrame f;
  while (receive_within(rx, f, 50 * kMs) == ReceiveResult::Frame) {
    CHECK(got < 16);
    CHECK_FALSE(f.frame.extended());
    ids[got++] = f.frame.id;
  }
  // SupervisorCommand, SupervisorHeartbeat, RobotStateX/Y, SurfaceAccel0..3, the planner's
  // PlannerHeartbeat and FootstepPlanHeader/Placement/Timing at base 0x100.
  const std::uint32_t expected[] = {0x100, 0x101, 0x108, 0x109, 0x110, 0x111, 0x112,
                                    0x113, 0x114, 0x130, 0x131, 0x132};
  UNSIGNED_LONGS_EQUAL(sizeof(expected) / sizeof(expected[0]), got);
  for (std::size_t i = 0; i < got; ++i) UNSIGNED_LONGS_EQUAL(expected[i], ids[i]);
  UNSIGNED_LONGS_EQUAL(0, rx.stats().rx_overflows);
}

// Steps the wall clock: only inside the test VM (CMPC_VM_GUEST=1), never on a machine someone uses.
TEST(SocketCanVcan, AWallClockStepBetweenArrivalAndReadMakesNoFrameOld) {
  const char* guest = std::getenv("CMPC_VM_GUEST");
  if (guest == nullptr || std::strcmp(guest, "1") != 0) {
    std::printf("\n  skipped: steps CLOCK_REALTIME, run only in the test VM\n");
    return;
  }
  LinuxMonotonicClock clock;
  SocketCanBus tx = open_bus();
  SocketCanBus rx = open_bus();
  TimestampedFrame got;
  CHECK_TRUE(rx.receive(got) == ReceiveResult::Empty);  // samples the offset
  const std::int64_t t_send = clock.now_ns();
  CHECK_TRUE(tx.send(make_frame(0x10, 1, 1)) == SendResult::Sent);
  usleep(10000);
  timespec now{};
  clock_gettime(CLOCK_REALTIME, &now);
  timespec stepped = now;
  stepped.tv_sec += 5;  // an NTP step forward after the frame's arrival
  CHECK(clock_settime(CLOCK_REALTIME, &stepped) == 0);
  CHECK_TRUE(rx.receive(got) == ReceiveResult::Frame);
  const std::int64_t t_read = clock.now_ns();
  clock_gettime(CLOCK_REALTIME, &now);
  now.tv_sec -= 5;
  CHECK(clock_settime(CLOCK_REALTIME, &now) == 0);
  std::printf("\n  stamp after a +5 s wall-clock step: %lld us after the send, %lld us before the read\n",
              static_cast<long long>((got.rx_time_ns - t_send) / 1000), static_cast<long long>((t_read - got.rx_time_ns) / 1000));
  CHECK(got.rx_time_ns >= t_send - 1 * kMs);  // not 5 s in the past
  CHECK(got.rx_time_ns <= t_read);
  UNSIGNED_LONGS_EQUAL(1, rx.clock_steps());
  // The next burst is stamped normally again.
  CHECK_TRUE(rx.receive(got) == ReceiveResult::Empty);
  const std::int64_t t_send2 = clock.now_ns();
  CHECK_TRUE(tx.send(make_frame(0x11, 1, 2)) == SendResult::Sent);
  CHECK_TRUE(receive_within(rx, got, 500 * kMs) == ReceiveResult::Frame);
  CHECK(got.rx_time_ns >= t_send2 - 1 * kMs && got.rx_time_ns <= t_send2 + 10 * kMs);
}

TEST_GROUP(LinuxClock){};

TEST(LinuxClock, AbsoluteSleepsKeepAFixedRateWithoutDrift) {
  LinuxMonotonicClock clock;
  const std::int64_t start = clock.now_ns();
  std::int64_t worst_late = 0;
  for (int i = 1; i <= 20; ++i) {
    const std::int64_t deadline = start + i * 5 * kMs;
    CHECK_TRUE(clock.sleep_until(deadline));
    const std::int64_t late = clock.now_ns() - deadline;
    CHECK(late >= 0);
    if (late > worst_late) worst_late = late;
  }
  // Absolute deadlines: total time is 100 ms plus one wake-up latency, not 20 of them.
  const std::int64_t total = clock.now_ns() - start;
  CHECK(total >= 100 * kMs && total <= 100 * kMs + 50 * kMs);
  std::printf("\n  clock: worst wake-up latency %lld us over 20 sleeps\n", static_cast<long long>(worst_late / 1000));
  CHECK_TRUE(clock.sleep_until(start));  // a passed deadline returns at once
}
