// The SocketCAN backend on a real CAN controller and its kernel driver: two Kvaser PCI cards
// (SJA1000, QEMU's kvaser_pci) on one emulated bus, can0 and can1, in the test VM only
// (CMPC_CAN_CONTROLLERS >= 2; each group is one CTest test, see CMakeLists.txt). The links are
// configured with iproute2 ($CMPC_IP) as a board's are.
//
// What QEMU's SJA1000 model does and does not do (hw/net/can/can_sja1000.c, QEMU 7.2): a
// transmission completes at once whether or not another node listens (no acknowledgement, no bit
// errors), its TX/RX error counter registers read 0 and the status register's error and bus bits
// never set, so the driver never reports error-warning, error-passive or bus-off; the receive FIFO
// (64 bytes) overruns. The error-state paths are therefore tested with the driver's error frames on
// vcan (test_socketcan_vcan.cpp) and the loop's reaction with a scripted bus
// (tests/firmware/test_loop_bus_health.cpp); here: what the driver itself reports and refuses.
#include <linux/can.h>
#include <net/if.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "cmpc_hal/can_link.hpp"
#include "cmpc_hal/linux_clock.hpp"
#include "cmpc_hal/socketcan_bus.hpp"

#include <CppUTest/TestHarness.h>

namespace {

using cmpc::hal::BusState;
using cmpc::hal::CanFrame;
using cmpc::hal::CanLinkInfo;
using cmpc::hal::LinuxMonotonicClock;
using cmpc::hal::ReceiveResult;
using cmpc::hal::SendResult;
using cmpc::hal::SocketCanBus;
using cmpc::hal::SocketCanConfig;
using cmpc::hal::TimestampedFrame;

constexpr std::int64_t kMs = 1000000;

bool controllers_present() {
  const char* n = std::getenv("CMPC_CAN_CONTROLLERS");
  return n != nullptr && std::atoi(n) >= 2;
}

// iproute2's ip and tc ($CMPC_IP, $CMPC_TC in the VM), as an integrator types them; the command's
// status is the check.
bool run_tool(const char* env, const char* fallback, const std::string& args) {
  const char* bin = std::getenv(env);
  const std::string cmd = std::string(bin != nullptr ? bin : fallback) + " " + args;
  const int rc = std::system(cmd.c_str());
  if (rc != 0) std::printf("\n  `%s` failed (status %d)\n", cmd.c_str(), rc);
  return rc == 0;
}
bool ip(const std::string& args) { return run_tool("CMPC_IP", "ip", args); }
bool tc(const std::string& args) { return run_tool("CMPC_TC", "tc", args); }

// A board's set-up: 1 Mbit/s, restart-ms as given, a transmit queue of `qlen` frames, up.
void configure(const char* link, int restart_ms, int qlen) {
  CHECK_TRUE(ip(std::string("link set ") + link + " down"));
  CHECK_TRUE(ip(std::string("link set ") + link + " type can bitrate 1000000 restart-ms " + std::to_string(restart_ms)));
  CHECK_TRUE(ip(std::string("link set ") + link + " txqueuelen " + std::to_string(qlen)));
  CHECK_TRUE(ip(std::string("link set ") + link + " up"));
}

SocketCanBus open_bus(const char* link, const SocketCanConfig& config = {}) {
  auto r = SocketCanBus::open(link, config);
  if (!r.ok()) {
    char line[160];
    FAIL(cmpc::hal::describe(r, line, sizeof(line)));
  }
  return static_cast<SocketCanBus&&>(r.bus);
}

CanFrame frame(std::uint32_t id, std::uint8_t seed) {
  CanFrame f;
  f.id = id;
  f.dlc = 8;
  for (std::uint8_t i = 0; i < 8; ++i) f.data[i] = static_cast<std::uint8_t>(seed + 31 * i);
  return f;
}

// Reads until the bus has been quiet for `quiet_ns`; returns the number of data frames.
unsigned drain_all(SocketCanBus& bus, std::int64_t quiet_ns, std::uint32_t* last_id = nullptr) {
  LinuxMonotonicClock clock;
  unsigned n = 0;
  std::int64_t last = clock.now_ns();
  TimestampedFrame f;
  while (clock.now_ns() - last < quiet_ns) {
    if (bus.receive(f) == ReceiveResult::Frame) {
      ++n;
      if (last_id != nullptr) *last_id = f.frame.id;
      last = clock.now_ns();
    } else {
      usleep(500);
    }
  }
  return n;
}

}  // namespace

TEST_GROUP(CanDriverState) {
  void setup() override {
    if (!controllers_present()) FAIL("needs the VM's two CAN controllers (CMPC_CAN_CONTROLLERS=2)");
  }
};

// What the driver tells about a configured controller, over rtnetlink, and what the backend makes
// of it: a controller (kind "can"), its bit rate and restart-ms, error-active, counters 0.
TEST(CanDriverState, TheLinkDescribesTheConfiguredController) {
  configure("can0", 100, 10);
  SocketCanBus bus = open_bus("can0");
  const CanLinkInfo& l = bus.link();
  CHECK_TRUE(l.is_controller);
  STRCMP_EQUAL("can", l.kind);
  CHECK_TRUE(l.up);
  CHECK_TRUE(l.has_state);
  CHECK_TRUE(l.state == BusState::Active);
  UNSIGNED_LONGS_EQUAL(1000000, l.bitrate);
  UNSIGNED_LONGS_EQUAL(100, l.restart_ms);
  UNSIGNED_LONGS_EQUAL(10, l.txqueuelen);
  CHECK_TRUE(l.has_error_counters);  // sja1000 reads its TXERR/RXERR registers
  UNSIGNED_LONGS_EQUAL(0, l.tx_errors);
  UNSIGNED_LONGS_EQUAL(0, l.rx_errors);
  std::printf("\n  can0: kind %s, bitrate %u, restart-ms %u, state %s, TEC %u REC %u, txqueuelen %u\n", l.kind,
              static_cast<unsigned>(l.bitrate), static_cast<unsigned>(l.restart_ms), cmpc::hal::to_string(l.state),
              static_cast<unsigned>(l.tx_errors), static_cast<unsigned>(l.rx_errors), static_cast<unsigned>(l.txqueuelen));
  char line[256];
  POINTERS_EQUAL(nullptr, cmpc::hal::describe_link_setup(l, "can0", line, sizeof(line)));  // restart-ms set
  CHECK_TRUE(bus.state() == BusState::Active);
  CHECK_TRUE(bus.refresh_link());
  UNSIGNED_LONGS_EQUAL(0, bus.stats().tx_error_counter);
}

// The kernel's restart rules, which recover() relies on: a manual restart is refused while
// restart-ms is set (the kernel restarts it then) and while the controller is not bus-off; with
// restart-ms 0 the set-up is warned about.
TEST(CanDriverState, RestartRequestsFollowTheKernelsRules) {
  configure("can0", 100, 10);
  SocketCanBus bus = open_bus("can0");
  const int index = static_cast<int>(if_nametoindex("can0"));
  LONGS_EQUAL(EINVAL, cmpc::hal::restart_can_link(index));
  configure("can0", 0, 10);
  SocketCanBus bus0 = open_bus("can0");
  UNSIGNED_LONGS_EQUAL(0, bus0.link().restart_ms);
  LONGS_EQUAL(EBUSY, cmpc::hal::restart_can_link(index));  // error-active: nothing to restart
  char line[256];
  const char* w = cmpc::hal::describe_link_setup(bus0.link(), "can0", line, sizeof(line));
  CHECK(w != nullptr);
  std::printf("\n  %s\n", w);
  CHECK(std::strstr(w, "ip link set can0 type can bitrate 1000000 restart-ms 100") != nullptr);
  configure("can0", 100, 10);
}

// The link taken down under an open bus (an operator's `ip link set can0 down`, a driver reset):
// the next send says Down, recover() fails while it is down and brings it back once it is up,
// with the bit rate kept; frames then cross again.
TEST(CanDriverState, ALinkTakenDownIsDownAndRecoveredWhenUp) {
  configure("can0", 100, 10);
  configure("can1", 100, 10);
  SocketCanBus tx = open_bus("can0");
  SocketCanBus rx = open_bus("can1");
  CHECK_TRUE(tx.send(frame(0x100, 1)) == SendResult::Sent);
  CHECK_EQUAL(1u, drain_all(rx, 50 * kMs));
  CHECK_TRUE(ip("link set can0 down"));
  SendResult r = tx.send(frame(0x100, 2));
  TimestampedFrame f;
  if (r == SendResult::Sent) (void)tx.receive(f);  // the socket's error arrives with the next call
  CHECK_TRUE(tx.state() == BusState::Down);
  CHECK_TRUE(tx.send(frame(0x100, 3)) == SendResult::Error);
  CHECK_FALSE(tx.recover());
  CHECK_TRUE(ip("link set can0 up"));
  CHECK_TRUE(tx.recover());
  CHECK_TRUE(tx.state() == BusState::Active);
  UNSIGNED_LONGS_EQUAL(1000000, tx.link().bitrate);
  CHECK_TRUE(tx.send(frame(0x100, 4)) == SendResult::Sent);
  CHECK_EQUAL(1u, drain_all(rx, 50 * kMs));
  UNSIGNED_LONGS_EQUAL(1, tx.stats().recoveries);
}

// What the emulation cannot provoke, measured so that it is known rather than assumed: a
// controller alone on the bus (can1 down: no node to acknowledge) would, on hardware, count an
// ACK error per frame (TEC +8) up to error-passive. QEMU's SJA1000 completes every transmission:
// all frames go, the driver reports no error and the counters stay 0. Should a QEMU release model
// acknowledgement, this fails, and the error-state tests can move here from vcan.
TEST(CanDriverState, ALoneControllerIsNeverUnacknowledgedInTheEmulation) {
  configure("can0", 100, 10);
  CHECK_TRUE(ip("link set can1 down"));
  SocketCanBus tx = open_bus("can0");
  unsigned sent = 0;
  for (unsigned i = 0; i < 40; ++i) {
    if (tx.send(frame(0x100, static_cast<std::uint8_t>(i))) == SendResult::Sent) ++sent;
    usleep(2000);
  }
  (void)drain_all(tx, 50 * kMs);  // error frames, if the driver sent any
  CHECK_TRUE(tx.refresh_link());
  std::printf("\n  can0 alone: %u of 40 frames sent, %llu error frames, state %s, TEC %u REC %u\n", sent,
              static_cast<unsigned long long>(tx.stats().error_frames), cmpc::hal::to_string(tx.state()),
              static_cast<unsigned>(tx.link().tx_errors), static_cast<unsigned>(tx.link().rx_errors));
  UNSIGNED_LONGS_EQUAL(40, sent);
  UNSIGNED_LONGS_EQUAL(0, tx.stats().error_frames);
  UNSIGNED_LONGS_EQUAL(0, tx.link().tx_errors);
  CHECK_TRUE(tx.state() == BusState::Active);  // the other tests configure can1 again
}

TEST_GROUP(CanQueueFull) {
  void setup() override {
    if (!controllers_present()) FAIL("needs the VM's two CAN controllers (CMPC_CAN_CONTROLLERS=2)");
  }
};

// A full transmit queue. QEMU's SJA1000 sends a frame within the register write that starts it,
// so the driver's queue never stops and a burst never fills it (measured: 2000 back-to-back sends
// into txqueuelen 1, all accepted). A real controller at 1 Mbit/s needs about 130 us per 8-byte
// frame; a token-bucket qdisc at 1 Mbit/s on can0 (16 bytes per frame as the kernel counts it:
// 128 us) gives the link that transmit time, and a queue of ten frames (limit 160 bytes), so the
// kernel's queue in front of the driver fills as on a board. A burst then meets ENOBUFS, which
// send() returns as QueueFull (counted in tx_rejected, the state stays active); every frame it
// accepted crosses the driver and arrives on can1, in order: none is lost silently.
TEST(CanQueueFull, ABurstIntoAFullQueueIsQueueFullAndNothingIsLost) {
  configure("can0", 100, 10);
  configure("can1", 100, 10);
  CHECK_TRUE(tc("qdisc replace dev can0 root tbf rate 1mbit burst 32 limit 160"));
  SocketCanBus tx = open_bus("can0");
  SocketCanBus rx = open_bus("can1");
  unsigned sent = 0, full = 0, errors = 0, received = 0, out_of_order = 0;
  std::uint8_t next_seed = 0;
  TimestampedFrame f;
  auto take = [&]() {
    while (rx.receive(f) == ReceiveResult::Frame) {
      if (f.frame.data[0] != next_seed) ++out_of_order;
      next_seed = static_cast<std::uint8_t>(f.frame.data[0] + 1);
      ++received;
    }
  };
  for (unsigned i = 0; i < 2000; ++i) {
    switch (tx.send(frame(0x100 + (sent & 0x3F), static_cast<std::uint8_t>(sent)))) {
      case SendResult::Sent: ++sent; break;
      case SendResult::QueueFull: ++full; break;
      case SendResult::Error: ++errors; break;
    }
    if ((i & 15) == 0) take();  // keep the receiving socket's queue short
  }
  const int err = tx.last_errno();
  LinuxMonotonicClock clock;
  for (const std::int64_t end = clock.now_ns() + 2000 * kMs; received < sent && clock.now_ns() < end;) {
    take();
    usleep(1000);
  }
  std::printf("\n  2000 sends at 1 Mbit/s into a queue of 10: %u sent, %u queue full (errno %d: %s), %u errors; "
              "%u received on can1 (%u out of order), %llu receive overflows\n",
              sent, full, err, std::strerror(err), errors, received, out_of_order,
              static_cast<unsigned long long>(rx.stats().rx_overflows));
  CHECK_TRUE(tc("qdisc del dev can0 root"));
  CHECK(full > 0);
  LONGS_EQUAL(ENOBUFS, err);
  UNSIGNED_LONGS_EQUAL(0, errors);
  UNSIGNED_LONGS_EQUAL(sent, received);
  UNSIGNED_LONGS_EQUAL(0, out_of_order);
  UNSIGNED_LONGS_EQUAL(0, rx.stats().rx_overflows);
  UNSIGNED_LONGS_EQUAL(full, tx.stats().tx_rejected);
  UNSIGNED_LONGS_EQUAL(sent, tx.stats().frames_out);
  CHECK_TRUE(tx.state() == BusState::Active);  // a full queue is not a bus fault
}
