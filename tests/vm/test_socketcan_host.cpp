// The SocketCAN backend's edges that need no CAN interface, on any Linux machine (sanitised in the
// debug preset): failed opens name the interface and the reason, a closed bus refuses everything
// and counts it, filters are validated, and the Linux clock sleeps to absolute deadlines.
#include <cstring>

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
