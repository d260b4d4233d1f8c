// Every fault class of the in-memory bus, injected from a seed over many seeds, is detected by the
// protocol's receiver with the right class, and no frame is lost unnoticed:
//   drop -> skipped (lost +1)            corrupt -> corrupted (+ lost 1: its data never arrives)
//   duplicate -> repeated                reorder -> skipped (lost +1), then the late one repeated
//   delay (> timeout) -> stale           sender stopped -> stale          bus-off -> stale
// and sum(ok + skipped) + sum(lost) + swallowed == frames the senders were told were sent.
// Faults are isolated (min_gap_frames) so each detection is attributable to one injection.
#include <cstdint>

#include "cmpc_hal/can_protocol.hpp"
#include "cmpc_hal/fake_clock.hpp"
#include "cmpc_hal/memory_bus.hpp"

#include <CppUTest/TestHarness.h>

using namespace cmpc::proto;
using namespace cmpc::hal;

namespace {

constexpr std::int64_t kPeriod = kDefaultPeriodNs;
constexpr std::size_t kSenders = 3;
constexpr Message kSent[kSenders] = {Message::SurfaceAccel0, Message::SurfaceAccel1, Message::RobotStateX};
constexpr std::size_t kController = kSenders;  // the receiving node

struct Outcome {
  std::uint64_t sent = 0;  // SendResult::Sent
  std::uint64_t send_errors = 0;
  std::uint64_t accepted = 0;  // ok + skipped
  std::uint64_t lost = 0;
  std::uint64_t corrupted = 0;
  std::uint64_t repeated = 0;
  std::uint64_t wrong_sequence = 0;
  std::uint64_t stale = 0;
  std::uint64_t rejected = 0;
  std::uint64_t swallowed = 0;
  std::uint64_t bus_off_events = 0;
  std::uint64_t faults[kFaultKindCount] = {};
  std::uint64_t log_entries = 0;
  std::uint64_t first_fault_time = 0;
};

FaultConfig config_for(std::uint64_t seed, const FaultKind* kinds, std::size_t n) {
  FaultConfig fc;
  fc.seed = seed;
  for (std::size_t i = 0; i < n; ++i) fc.rate(kinds[i]) = 30000 / static_cast<std::uint32_t>(n);
  fc.delay_min_ns = 4 * kPeriod + 1;  // beyond the 3-period timeout: a delay the receiver must see
  fc.delay_max_ns = 6 * kPeriod;
  fc.stop_ns = 8 * kPeriod;
  fc.bus_off_ns = 5 * kPeriod;
  fc.min_gap_frames = 30;  // > 10 ticks of 3 frames: every fault resolves before the next
  return fc;
}

void drain(MemoryBusNode& node, ProtocolReceiver& rx) {
  TimestampedFrame in;
  while (node.receive(in) == ReceiveResult::Frame) {
    DecodedFrame d;
    (void)rx.receive(in, d);
  }
}

Outcome run_campaign(const FaultConfig& fc, int ticks) {
  FakeClock clock;
  MemoryBus bus(clock, kSenders + 1, fc);
  const CanFilter ours{kDefaultBaseId, 0x700, false};
  CHECK(bus.node(kController).set_filters(&ours, 1));
  ProtocolReceiver rx;
  rx.reset(0);
  SenderCounters counters[kSenders];
  Outcome o;
  for (int tick = 0; tick < ticks + 20; ++tick) {
    if (tick == ticks) bus.pause_faults(true);  // trailing clean ticks resolve the last fault
    for (std::size_t s = 0; s < kSenders; ++s) {
      MemoryBusNode& node = bus.node(s);
      if (node.state() == BusState::BusOff) (void)node.recover();
      CanFrame f;
      const double v[] = {0.001 * tick, -0.002 * static_cast<double>(s)};
      CHECK(encode(ProtocolConfig{}, kSent[s], v, counters[s].take(kSent[s]), f) == EncodeStatus::Ok);
      const SendResult r = node.send(f);
      if (r == SendResult::Sent) ++o.sent;
      if (r == SendResult::Error) ++o.send_errors;
    }
    (void)rx.poll(clock.now_ns());
    drain(bus.node(kController), rx);
    clock.advance(kPeriod);
  }
  bus.flush(true);
  drain(bus.node(kController), rx);
  for (Message m : kSent) {
    const E2eCounters& c = rx.monitor(m).counters();
    o.accepted += c.ok + c.skipped;
    o.lost += c.lost;
    o.corrupted += c.corrupted;
    o.repeated += c.repeated;
    o.wrong_sequence += c.wrong_sequence;
    o.stale += c.stale_events;
    o.rejected += c.rejected;
  }
  o.swallowed = bus.stats().swallowed;
  for (std::size_t s = 0; s < kSenders; ++s) o.bus_off_events += bus.node(s).stats().bus_off_events;
  for (std::size_t k = 0; k < kFaultKindCount; ++k) o.faults[k] = bus.stats().faults[k];
  o.log_entries = bus.fault_count();
  CHECK_EQUAL(0u, bus.stats().faults_suppressed);
  CHECK_EQUAL(0u, bus.node(kController).stats().rx_overflows);
  return o;
}

std::uint64_t n(const Outcome& o, FaultKind k) { return o.faults[static_cast<std::size_t>(k)]; }

// The detection each fault class must cause, exactly, and the no-frame-lost-unnoticed balance.
void check_detected(const Outcome& o) {
  using K = FaultKind;
  CHECK_EQUAL(n(o, K::Corrupt), o.corrupted);
  CHECK_EQUAL(n(o, K::Duplicate), o.repeated);
  CHECK_EQUAL(n(o, K::Reorder), o.wrong_sequence);  // the late frame: behind the last accepted
  CHECK_EQUAL(n(o, K::Drop) + n(o, K::Corrupt) + n(o, K::Reorder), o.lost);
  CHECK_EQUAL(n(o, K::Delay) + n(o, K::SenderStopped) + n(o, K::BusOff), o.stale);
  CHECK_EQUAL(n(o, K::BusOff), o.bus_off_events);
  CHECK((o.send_errors == 0) == (n(o, K::BusOff) == 0));  // every send fails while bus-off
  CHECK_EQUAL(0u, o.rejected);
  CHECK_EQUAL(o.sent, o.accepted + o.lost + o.swallowed);
  std::uint64_t total = 0;
  for (std::uint64_t f : o.faults) total += f;
  CHECK_EQUAL(total, o.log_entries);
}

constexpr int kSeeds = 40;
constexpr int kTicks = 1000;

void campaign(FaultKind kind) {
  std::uint64_t injected = 0;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    const Outcome o = run_campaign(config_for(static_cast<std::uint64_t>(seed) * 7919u, &kind, 1), kTicks);
    check_detected(o);
    injected += n(o, kind);
  }
  CHECK(injected >= 10u * kSeeds);  // the class was really exercised
}

}  // namespace

TEST_GROUP(MemoryBusFaults){};

TEST(MemoryBusFaults, DropIsSkipped) { campaign(FaultKind::Drop); }
TEST(MemoryBusFaults, CorruptIsCorrupted) { campaign(FaultKind::Corrupt); }
TEST(MemoryBusFaults, DuplicateIsRepeated) { campaign(FaultKind::Duplicate); }
TEST(MemoryBusFaults, ReorderIsSkippedThenWrongSequence) { campaign(FaultKind::Reorder); }
TEST(MemoryBusFaults, DelayIsStale) { campaign(FaultKind::Delay); }
TEST(MemoryBusFaults, StoppedSenderIsStale) { campaign(FaultKind::SenderStopped); }
TEST(MemoryBusFaults, BusOffIsStale) { campaign(FaultKind::BusOff); }

TEST(MemoryBusFaults, AllClassesMixed) {
  const FaultKind all[] = {FaultKind::Drop,      FaultKind::Delay,         FaultKind::Corrupt, FaultKind::Reorder,
                           FaultKind::Duplicate, FaultKind::SenderStopped, FaultKind::BusOff};
  std::uint64_t per_kind[kFaultKindCount] = {};
  for (int seed = 1; seed <= kSeeds; ++seed) {
    const Outcome o = run_campaign(config_for(static_cast<std::uint64_t>(seed), all, kFaultKindCount), kTicks);
    check_detected(o);
    for (std::size_t k = 0; k < kFaultKindCount; ++k) per_kind[k] += o.faults[k];
  }
  for (std::uint64_t c : per_kind) CHECK(c > 0);
}

TEST(MemoryBusFaults, SameSeedSameFaults) {
  const FaultKind all[] = {FaultKind::Drop, FaultKind::Corrupt, FaultKind::Delay, FaultKind::Duplicate};
  const Outcome a = run_campaign(config_for(42, all, 4), 500);
  const Outcome b = run_campaign(config_for(42, all, 4), 500);
  const Outcome c = run_campaign(config_for(43, all, 4), 500);
  for (std::size_t k = 0; k < kFaultKindCount; ++k) CHECK_EQUAL(a.faults[k], b.faults[k]);
  CHECK_EQUAL(a.accepted, b.accepted);
  CHECK_EQUAL(a.lost, b.lost);
  bool differs = a.accepted != c.accepted;
  for (std::size_t k = 0; k < kFaultKindCount; ++k) differs = differs || a.faults[k] != c.faults[k];
  CHECK(differs);
}

TEST_GROUP(MemoryBusBasics) {
  FakeClock clock;
};

TEST(MemoryBusBasics, ScriptedFaultsAreLoggedWithFrameKindAndTime) {
  MemoryBus bus(clock, 2);
  CanFrame f;
  CHECK(encode(ProtocolConfig{}, ZmpSetpointMsg{0.1, 0.2}, 4, f) == EncodeStatus::Ok);
  clock.advance(12345);
  CHECK(bus.inject_next(0, FaultKind::Corrupt, 3 | (0x81 << 8)));
  CHECK(bus.node(0).send(f) == SendResult::Sent);
  CHECK_EQUAL(1u, bus.fault_count());
  const FaultEvent& e = bus.fault_log()[0];
  CHECK(e.kind == FaultKind::Corrupt);
  CHECK_EQUAL(f.id, e.frame.id);
  CHECK_EQUAL(12345, e.time_ns);
  CHECK_EQUAL(0, e.node);
  TimestampedFrame in;
  CHECK(bus.node(1).receive(in) == ReceiveResult::Frame);
  CHECK_EQUAL(12345, in.rx_time_ns);
  CHECK_EQUAL(f.data[3] ^ 0x81, in.frame.data[3]);
  DecodedFrame d;
  CHECK(decode(ProtocolConfig{}, in.frame, d) == DecodeStatus::CrcMismatch);
  CHECK_FALSE(bus.inject_next(2, FaultKind::Drop));
}

TEST(MemoryBusBasics, NodesDoNotHearThemselvesAndFiltersApply) {
  MemoryBus bus(clock, 3);
  const CanFilter only_0x120{0x120, 0x7FF, false};
  CHECK(bus.node(2).set_filters(&only_0x120, 1));
  CanFrame a;
  a.id = 0x120;
  a.dlc = 1;
  CanFrame b = a;
  b.id = 0x121;
  CHECK(bus.node(0).send(a) == SendResult::Sent);
  CHECK(bus.node(0).send(b) == SendResult::Sent);
  TimestampedFrame in;
  CHECK(bus.node(0).receive(in) == ReceiveResult::Empty);
  CHECK(bus.node(1).receive(in) == ReceiveResult::Frame);
  CHECK(bus.node(1).receive(in) == ReceiveResult::Frame);
  CHECK_EQUAL(0x121u, in.frame.id);
  CHECK(bus.node(2).receive(in) == ReceiveResult::Frame);
  CHECK_EQUAL(0x120u, in.frame.id);
  CHECK(bus.node(2).receive(in) == ReceiveResult::Empty);
  CanFilter too_many[CanBus::kMaxFilters + 1] = {};
  CHECK_FALSE(bus.node(2).set_filters(too_many, CanBus::kMaxFilters + 1));
  CanFrame bad = a;
  bad.id = 0x800;  // 12 bits in a standard frame
  CHECK(bus.node(0).send(bad) == SendResult::Error);
  CHECK_EQUAL(1u, bus.node(0).stats().tx_rejected);
  CHECK_EQUAL(2u, bus.node(0).stats().frames_out);
}

TEST(MemoryBusBasics, ReceiveQueueOverflowIsCounted) {
  MemoryBus bus(clock, 2);
  CanFrame a;
  a.id = 0x10;
  for (std::size_t i = 0; i < MemoryBusNode::kRxCapacity + 5; ++i) CHECK(bus.node(0).send(a) == SendResult::Sent);
  CHECK_EQUAL(5u, bus.node(1).stats().rx_overflows);
}

TEST(MemoryBusBasics, BusOffNeedsRecoveryAfterItsTime) {
  MemoryBus bus(clock, 2);
  CHECK(bus.force_bus_off(0, 1000));
  CHECK(bus.node(0).state() == BusState::BusOff);
  CanFrame a;
  CHECK(bus.node(0).send(a) == SendResult::Error);
  CHECK_FALSE(bus.node(0).recover());
  clock.advance(1000);
  CHECK(bus.node(0).recover());
  CHECK(bus.node(0).state() == BusState::Active);
  CHECK(bus.node(0).send(a) == SendResult::Sent);
  CHECK_EQUAL(1u, bus.node(0).stats().bus_off_events);
  CHECK_EQUAL(1u, bus.node(0).stats().recoveries);
}

TEST(MemoryBusBasics, FakeClockSleepAdvancesTime) {
  CHECK_EQUAL(0, clock.now_ns());
  CHECK(clock.sleep_until(5000));
  CHECK_EQUAL(5000, clock.now_ns());
  CHECK(clock.sleep_until(100));  // passed: returns at once, never goes back
  CHECK_EQUAL(5000, clock.now_ns());
  CHECK_FALSE(clock.set(10));
  CHECK_EQUAL(2u, clock.sleeps());
}
