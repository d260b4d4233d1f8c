// The bare-metal backend over a scripted fake peripheral (this file defines the port functions:
// the backend has no defaults): send results by mailbox state, error frames consumed and counted,
// bus-off transitions counted once, overrun deltas across the port counter's wrap, recovery,
// filters, the clock's sleep, and Down when the port refuses to start.
#include <cstdint>
#include <initializer_list>

#include "cmpc_hal/baremetal_can.hpp"
#include "cmpc_hal/baremetal_port.h"

#include <CppUTest/TestHarness.h>

using namespace cmpc::hal;

namespace {
struct FakePeripheral {
  bool init_ok = true;
  int tx_result = 1;
  // A fixed queue: CppUTest's leak check sees every heap block a test leaves behind.
  cmpc_port_frame rx[8] = {};
  int rx_head = 0;
  int rx_size = 0;
  void queue(std::initializer_list<cmpc_port_frame> frames) {
    rx_head = 0;
    rx_size = 0;
    for (const cmpc_port_frame& f : frames) rx[rx_size++] = f;
  }
  cmpc_port_can_status status{CMPC_PORT_CAN_ACTIVE, 0, 0, 0};
  bool restart_clears_bus_off = true;
  int filters_set = -1;
  std::int64_t now = 0;
  std::uint32_t last_filter_id = 0;
} fake;
}  // namespace

extern "C" {
int cmpc_port_can_init(uint32_t) { return fake.init_ok ? 0 : -1; }
int cmpc_port_can_tx(const cmpc_port_frame*) { return fake.tx_result; }
int cmpc_port_can_rx(cmpc_port_frame* f) {
  if (fake.rx_size == 0) return 0;
  *f = fake.rx[fake.rx_head++];
  --fake.rx_size;
  return 1;
}
int cmpc_port_can_set_filter(uint8_t index, uint32_t id, uint32_t, uint8_t) {
  fake.filters_set = index + 1;
  fake.last_filter_id = id;
  return 0;
}
int cmpc_port_can_filters_clear(void) {
  fake.filters_set = 0;
  return 0;
}
void cmpc_port_can_get_status(cmpc_port_can_status* s) { *s = fake.status; }
int cmpc_port_can_restart(void) {
  if (fake.restart_clears_bus_off) fake.status.state = CMPC_PORT_CAN_ACTIVE;
  return 0;
}
int64_t cmpc_port_timer_now_ns(void) { return fake.now; }
void cmpc_port_idle(void) { fake.now += 250; }
}

TEST_GROUP(BareMetalBackend) {
  BareMetalCanBus bus;
  void setup() override {
    fake = FakePeripheral{};
    CHECK(bus.open(500000));
  }
};

TEST(BareMetalBackend, SendMapsMailboxResults) {
  CanFrame f;
  f.id = 0x123;
  f.dlc = 8;
  CHECK(bus.send(f) == SendResult::Sent);
  fake.tx_result = 0;
  CHECK(bus.send(f) == SendResult::QueueFull);
  fake.tx_result = -5;
  CHECK(bus.send(f) == SendResult::Error);
  fake.tx_result = 1;
  f.id = 0x800;
  CHECK(bus.send(f) == SendResult::Error);  // malformed never reaches the port
  CHECK_EQUAL(1u, bus.stats().frames_out);
  CHECK_EQUAL(3u, bus.stats().tx_rejected);
}

TEST(BareMetalBackend, ErrorFramesAreCountedNeverReturned) {
  cmpc_port_frame err{};
  err.flags = CanFrame::kError;
  cmpc_port_frame data{};
  data.id = 0x208;
  data.dlc = 8;
  data.data[7] = 0x5A;
  data.rx_time_ns = 777;
  fake.queue({err, err, data});
  TimestampedFrame in;
  CHECK(bus.receive(in) == ReceiveResult::Frame);
  CHECK_EQUAL(0x208u, in.frame.id);
  CHECK_EQUAL(0x5A, in.frame.data[7]);
  CHECK_EQUAL(777, in.rx_time_ns);
  CHECK_EQUAL(2u, bus.stats().error_frames);
  CHECK(bus.receive(in) == ReceiveResult::Empty);
  cmpc_port_frame no_stamp = data;
  no_stamp.rx_time_ns = -1;
  fake.now = 4242;
  fake.queue({no_stamp});
  CHECK(bus.receive(in) == ReceiveResult::Frame);
  CHECK_EQUAL(4242, in.rx_time_ns);  // no hardware stamp: the timer at receive
}

TEST(BareMetalBackend, BusOffCountedOnceAndRecovered) {
  fake.status.state = CMPC_PORT_CAN_BUS_OFF;
  CanFrame f;
  CHECK(bus.send(f) == SendResult::Error);
  CHECK(bus.send(f) == SendResult::Error);
  CHECK(bus.state() == BusState::BusOff);
  CHECK_EQUAL(1u, bus.stats().bus_off_events);
  fake.restart_clears_bus_off = false;
  CHECK_FALSE(bus.recover());
  fake.restart_clears_bus_off = true;
  CHECK(bus.recover());
  CHECK(bus.state() == BusState::Active);
  CHECK_EQUAL(1u, bus.stats().recoveries);
}

TEST(BareMetalBackend, WarningAndPassiveAreStatesWithTheErrorCounters) {
  CanFrame f;
  f.id = 0x10;
  f.dlc = 8;
  fake.status.state = CMPC_PORT_CAN_WARNING;
  fake.status.tx_errors = 100;
  fake.status.rx_errors = 7;
  CHECK(bus.send(f) == SendResult::Sent);  // still error-active: frames go
  CHECK(bus.state() == BusState::Warning);
  CHECK_EQUAL(100u, bus.stats().tx_error_counter);
  CHECK_EQUAL(7u, bus.stats().rx_error_counter);
  fake.status.state = CMPC_PORT_CAN_PASSIVE;
  fake.status.tx_errors = 136;
  CHECK(bus.send(f) == SendResult::Sent);  // error-passive still sends
  CHECK(bus.send(f) == SendResult::Sent);
  CHECK(bus.state() == BusState::Passive);
  CHECK(bus.recover());  // on the bus: nothing to recover
  CHECK_EQUAL(136u, bus.stats().tx_error_counter);
  fake.status = cmpc_port_can_status{CMPC_PORT_CAN_ACTIVE, 0, 0, 0};
  CHECK(bus.send(f) == SendResult::Sent);
  CHECK(bus.state() == BusState::Active);
  CHECK_EQUAL(0u, bus.stats().tx_error_counter);
  CHECK_EQUAL(1u, bus.stats().warning_events);  // each transition once, not each call
  CHECK_EQUAL(1u, bus.stats().passive_events);
  CHECK_EQUAL(0u, bus.stats().recoveries);
}

TEST(BareMetalBackend, OverrunsAreDeltasAcrossTheWrap) {
  fake.status.rx_overruns = 0xFFFFFFF0u;
  BareMetalCanBus fresh;
  CHECK(fresh.open(500000));
  fake.status.rx_overruns = 0x00000005u;
  TimestampedFrame in;
  CHECK(fresh.receive(in) == ReceiveResult::Empty);
  CHECK_EQUAL(0x15u, fresh.stats().rx_overflows);
}

TEST(BareMetalBackend, FiltersGoToThePort) {
  const CanFilter f[2] = {{0x100, 0x700, false}, {0x200, 0x7FF, false}};
  CHECK(bus.set_filters(f, 2));
  CHECK_EQUAL(2, fake.filters_set);
  CHECK_EQUAL(0x200u, fake.last_filter_id);
  CHECK_FALSE(bus.set_filters(f, CanBus::kMaxFilters + 1));
}

TEST(BareMetalBackend, ClockIdlesUntilTheDeadline) {
  BareMetalClock clock;
  fake.now = 1000;
  CHECK(clock.sleep_until(2000));
  CHECK(clock.now_ns() >= 2000);
}

TEST(BareMetalBackend, DownWhenThePortRefuses) {
  fake.init_ok = false;
  BareMetalCanBus down;
  CHECK_FALSE(down.open(500000));
  CHECK(down.state() == BusState::Down);
  CanFrame f;
  CHECK(down.send(f) == SendResult::Error);
  TimestampedFrame in;
  CHECK(down.receive(in) == ReceiveResult::Error);
  CHECK_FALSE(down.recover());
}
