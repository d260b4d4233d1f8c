// The protocol receiver's state moves only on frames it accepts (issue 22 class 7): a frame that
// fails any check -- CRC, reserved bits, a value out of range -- leaves the message's alive
// counter and freshness where they were. The timeouts follow the configured period (a 50 ms
// period detects a skipped counter), and only a data frame ends a lock-step burst.
#include <cstdint>

#include "cmpc_hal/can_protocol.hpp"

#include <CppUTest/TestHarness.h>

using namespace cmpc::proto;
using cmpc::hal::CanFrame;
using cmpc::hal::TimestampedFrame;

namespace {

TimestampedFrame state_frame(const ProtocolConfig& c, double com, std::uint8_t counter, std::int64_t t) {
  TimestampedFrame f;
  RobotStateMsg m{Axis::X, com, 0.0};
  CHECK(encode(c, m, counter, f.frame) == EncodeStatus::Ok);
  f.rx_time_ns = t;
  return f;
}

// A CRC-good RobotStateX frame whose position is one count beyond the range.
TimestampedFrame out_of_range_frame(const ProtocolConfig& c, std::uint8_t counter, std::int64_t t) {
  TimestampedFrame f = state_frame(c, 0.0, counter, t);
  std::uint64_t word = 0;
  for (int i = 7; i >= 0; --i) word = (word << 8) | f.frame.data[i];
  const SignalSpec& s = signal(Message::RobotStateX, 0);
  const std::uint64_t raw = static_cast<std::uint64_t>(s.raw_max + 1);
  word = (word & ~(((std::uint64_t{1} << s.width) - 1) << s.start_bit)) | (raw << s.start_bit);
  for (int i = 0; i < 8; ++i) f.frame.data[i] = static_cast<std::uint8_t>(word >> (8 * i));
  f.frame.data[0] = e2e_crc(f.frame.id, f.frame.data);
  return f;
}

}  // namespace

TEST_GROUP(ReceiverState){};

TEST(ReceiverState, ARejectedFrameMovesNothing) {
  const ProtocolConfig c{};
  ProtocolReceiver rx(c);
  rx.reset(0);
  DecodedFrame d;
  CHECK(rx.receive(state_frame(c, 0.1, 3, 10000000), d).usable());
  const E2eMonitor before = rx.monitor(Message::RobotStateX);
  // Counter 4, CRC good, value out of range: rejected, and the monitor exactly as it was.
  const RxVerdict v = rx.receive(out_of_range_frame(c, 4, 20000000), d);
  CHECK(v.status == DecodeStatus::OutOfRange);
  CHECK(v.e2e == RxClass::Rejected);
  CHECK_FALSE(v.usable());
  const E2eMonitor& after = rx.monitor(Message::RobotStateX);
  CHECK_EQUAL(before.last_good_ns(), after.last_good_ns());
  CHECK_EQUAL(before.counters().ok, after.counters().ok);
  CHECK_EQUAL(1u, after.counters().rejected);
  // The genuine frame with counter 4 is accepted, not dropped as repeated; its data is intact.
  const RxVerdict g = rx.receive(state_frame(c, 0.2, 4, 30000000), d);
  CHECK(g.e2e == RxClass::Ok);
  CHECK(g.usable());
  DOUBLES_EQUAL(0.2, d.value[0], 1e-9);
  CHECK_EQUAL(0u, rx.monitor(Message::RobotStateX).counters().repeated);
}

TEST(ReceiverState, OnlyRejectedFramesLeaveTheMessageStale) {
  const ProtocolConfig c{};
  ProtocolReceiver rx(c);
  rx.reset(0);
  DecodedFrame d;
  CHECK(rx.receive(state_frame(c, 0.1, 0, 0), d).usable());
  for (std::uint8_t k = 1; k < 10; ++k) {
    const std::int64_t t = k * c.period_ns;
    CHECK_FALSE(rx.receive(out_of_range_frame(c, k, t), d).usable());
    rx.poll(t);
  }
  CHECK(rx.monitor(Message::RobotStateX).stale());  // the telemetry does not call it alive
  CHECK_EQUAL(1u, rx.monitor(Message::RobotStateX).counters().stale_events);
}

// N = 20: a 50 ms period. Every third frame's predecessor is lost: each counts as a skip of one
// frame, none as stale (the timeout is 3 x 50 ms, not 30 ms).
TEST(ReceiverState, FiftyMillisecondPeriodDetectsASkippedCounter) {
  ProtocolConfig c{};
  c.period_ns = 50 * kMs;
  CHECK(valid(c));
  CHECK_EQUAL(150 * kMs, timeout_ns(c, Message::RobotStateX));
  ProtocolReceiver rx(c);
  rx.reset(0);
  DecodedFrame d;
  std::uint8_t counter = 0;
  int sent = 0;
  for (int k = 0; k < 100; ++k) {
    if (k % 3 == 2) {
      counter = next_counter(counter);  // this period's frame is lost
      continue;
    }
    CHECK(rx.receive(state_frame(c, 0.0, counter, k * c.period_ns), d).usable());
    counter = next_counter(counter);
    rx.poll(k * c.period_ns);
    ++sent;
  }
  const E2eCounters& e = rx.monitor(Message::RobotStateX).counters();
  CHECK_EQUAL(33u, e.skipped);
  CHECK_EQUAL(33u, e.lost);
  CHECK_EQUAL(0u, e.stale_events);
  CHECK_EQUAL(1u, e.resyncs);
  CHECK_EQUAL(static_cast<std::uint64_t>(sent - 33), e.ok);
}

TEST(ReceiverState, TimeoutsFollowThePeriodAndTheirBounds) {
  ProtocolConfig c{};
  CHECK_EQUAL(30 * kMs, timeout_ns(c, Message::RobotStateY));
  CHECK_EQUAL(300 * kMs, timeout_ns(c, Message::ControllerCounters));
  CHECK_EQUAL(0, timeout_ns(c, Message::SupervisorCommand));  // sporadic: never stale
  CHECK_EQUAL(kDefaultCounterTimeoutNs, counter_timeout_ns(c, Message::SupervisorCommand));
  c.timeout_periods = 1;  // a single period's jitter would make every frame stale
  CHECK_FALSE(valid(c));
  c.timeout_periods = kMaxCounterJump + 2;  // a loss the counter reads as a wrong sequence
  CHECK_FALSE(valid(c));
  c.timeout_periods = 3;
  c.period_ns = 0;
  CHECK_FALSE(valid(c));
}

TEST(ReceiverState, OnlyADataFrameEndsTheBurst) {
  const ProtocolConfig c{};
  CanFrame f = state_frame(c, 0.0, 0, 0).frame;
  CHECK_FALSE(is_burst_end(c, f));  // RobotStateX
  RobotStateMsg y{Axis::Y, 0.0, 0.0};
  CHECK(encode(c, y, 0, f) == EncodeStatus::Ok);
  CHECK(is_burst_end(c, f));
  CanFrame remote;  // "109#R": the identifier, no data
  remote.id = can_id(c, kBurstEnd);
  remote.flags = CanFrame::kRemote;
  remote.dlc = 0;
  CHECK_FALSE(is_burst_end(c, remote));
  remote.dlc = 8;
  CHECK_FALSE(is_burst_end(c, remote));
  CanFrame extended = f;
  extended.flags = CanFrame::kExtended;
  CHECK_FALSE(is_burst_end(c, extended));
}

// A node's receiver (ReceiverFor a set of messages) keeps monitors for its set only and judges
// those messages exactly as the every-message receiver does: over a random stream of every
// message's frames -- good, corrupted, out of range, repeated, skipped, late -- its verdicts, E2E
// counters and staleness for the controller's messages equal ProtocolReceiver's; a frame of any
// other message is NotReceived (counted, nothing else), whose monitor() reads idle.
TEST(ReceiverState, ANodeReceiverJudgesItsMessagesAsTheFullOneAndRefusesTheRest) {
  static_assert(ControllerReceiver::kSlots == 12, "the controller receiver keeps 12 monitors");
  CHECK_EQUAL(12u, message_count(kControllerMessages));
  CHECK(sizeof(ProtocolReceiver) - sizeof(ControllerReceiver) >= 5 * sizeof(E2eMonitor));
  for (std::size_t k = 0; k < kMessageCount; ++k)
    CHECK_EQUAL(received_by_controller(kMessages[k].message), ControllerReceiver::receives(kMessages[k].message));
  const ProtocolConfig c{};
  ProtocolReceiver all(c);
  ControllerReceiver mine(c);
  all.reset(0);
  mine.reset(0);
  std::uint8_t counter[kMessageCount] = {};
  std::uint64_t state = 18;
  const auto next = [&state]() {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<std::uint32_t>(state >> 33);
  };
  std::uint64_t foreign = 0;
  std::int64_t t = 0;
  for (int i = 0; i < 20000; ++i) {
    t += static_cast<std::int64_t>(next() % 4000000u);  // 0..4 ms: some messages go stale
    const Message m = kMessages[next() % kMessageCount].message;
    TimestampedFrame f;
    f.rx_time_ns = t;
    // Counter: mostly the next one, sometimes repeated or jumped.
    const std::uint32_t r = next() % 16u;
    counter[index(m)] = static_cast<std::uint8_t>((counter[index(m)] + (r == 0 ? 0u : (r == 1 ? 3u : 1u))) % kCounterModulo);
    double values[kMaxSignalsPerMessage] = {};
    for (std::size_t s = 0; s < spec(m).signal_count; ++s) values[s] = signal(m, s).min();
    CHECK(encode(c, m, values, counter[index(m)], f.frame) == EncodeStatus::Ok);
    if (next() % 8u == 0) {  // the top bit set: reserved or out of range, CRC good
      f.frame.data[7] = static_cast<std::uint8_t>(f.frame.data[7] ^ 0x80u);
      f.frame.data[0] = e2e_crc(f.frame.id, f.frame.data);
    }
    if (next() % 16u == 0) f.frame.data[0] ^= 0x5A;  // corrupted
    DecodedFrame da, dm;
    const RxVerdict va = all.receive(f, da), vm = mine.receive(f, dm);
    if (!ControllerReceiver::receives(m)) {
      CHECK(vm.status == DecodeStatus::NotReceived);
      CHECK_FALSE(vm.usable());
      ++foreign;
    } else {
      CHECK(va.status == vm.status);
      CHECK(va.e2e == vm.e2e);
      CHECK_EQUAL(va.lost, vm.lost);
      if (va.usable()) CHECK_EQUAL(da.raw[0], dm.raw[0]);
    }
    (void)all.poll(t);
    (void)mine.poll(t);
  }
  CHECK(foreign > 1000);
  CHECK_EQUAL(foreign, mine.counters().not_received);
  CHECK_EQUAL(0u, all.counters().not_received);
  for (std::size_t k = 0; k < kMessageCount; ++k) {
    const Message m = kMessages[k].message;
    const E2eCounters &a = all.monitor(m).counters(), &b = mine.monitor(m).counters();
    if (ControllerReceiver::receives(m)) {
      CHECK(a.ok > 0);
      CHECK_EQUAL(a.ok, b.ok);
      CHECK_EQUAL(a.corrupted, b.corrupted);
      CHECK_EQUAL(a.repeated, b.repeated);
      CHECK_EQUAL(a.skipped, b.skipped);
      CHECK_EQUAL(a.lost, b.lost);
      CHECK_EQUAL(a.wrong_sequence, b.wrong_sequence);
      CHECK_EQUAL(a.rejected, b.rejected);
      CHECK_EQUAL(a.stale_events, b.stale_events);
      CHECK_EQUAL(a.resyncs, b.resyncs);
      CHECK_EQUAL(all.monitor(m).stale(), mine.monitor(m).stale());
    } else {
      CHECK(&mine.monitor(m) == &kIdleMonitor);
      CHECK_EQUAL(0u, b.ok + b.corrupted + b.rejected + b.stale_events);
    }
  }
}
