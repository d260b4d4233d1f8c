// Encoding, decoding, the receiver and the in-memory bus (with faults) allocate nothing once
// constructed: every malloc of the process is counted (tests/core/allocation_counter.cpp), and a
// positive control shows the counter would see one.
#include <cstdint>
#include <cstdlib>

#include "../core/allocation_counter.hpp"
#include "cmpc_hal/can_protocol.hpp"
#include "cmpc_hal/fake_clock.hpp"
#include "cmpc_hal/memory_bus.hpp"

#include <CppUTest/TestHarness.h>

using namespace cmpc::proto;
using namespace cmpc::hal;

namespace {
void* volatile escaped = nullptr;
}

TEST_GROUP(HalAllocatesNothing){};

TEST(HalAllocatesNothing, CounterSeesAnAllocation) {
  CHECK(cmpc_test::allocation_counter_installed());
  cmpc_test::start_counting_allocations();
  escaped = std::malloc(16);
  const unsigned long n = cmpc_test::stop_counting_allocations();
  std::free(escaped);
  CHECK(n >= 1);
}

TEST(HalAllocatesNothing, CodecReceiverAndBus) {
  FakeClock clock;
  FaultConfig fc;
  fc.seed = 3;
  for (auto& r : fc.rate_ppm) r = 20000;
  fc.delay_min_ns = 50 * kMs;
  fc.delay_max_ns = 60 * kMs;
  fc.stop_ns = 80 * kMs;
  fc.bus_off_ns = 50 * kMs;
  fc.min_gap_frames = 5;
  MemoryBus bus(clock, 2, fc);
  ProtocolReceiver rx;
  SenderCounters counters;
  std::uint64_t usable = 0;
  cmpc_test::start_counting_allocations();
  rx.reset(0);
  for (int tick = 0; tick < 2000; ++tick) {
    if (bus.node(0).state() == BusState::BusOff) (void)bus.node(0).recover();
    CanFrame f;
    const ZmpSetpointMsg zmp{0.001 * tick, -0.001 * tick};
    if (encode(ProtocolConfig{}, zmp, counters.take(Message::ZmpSetpoint), f) == EncodeStatus::Ok) {
      (void)bus.node(0).send(f);
    }
    TimestampedFrame in;
    while (bus.node(1).receive(in) == ReceiveResult::Frame) {
      DecodedFrame d;
      ZmpSetpointMsg back;
      if (rx.receive(in, d).usable() && unpack(d, back)) ++usable;
    }
    (void)rx.poll(clock.now_ns());
    clock.advance(kDefaultPeriodNs);
  }
  const unsigned long allocations = cmpc_test::stop_counting_allocations();
  CHECK_EQUAL(0ul, allocations);
  CHECK(usable > 1000);
  CHECK(bus.fault_count() > 10);
}
