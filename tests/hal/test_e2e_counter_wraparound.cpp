// The receiver's alive-counter logic: ok through several wrap-arounds, repeated, skipped with the
// number lost (also across the wrap), old frames, corrupted frames, stale after the timeout and a
// resync afterwards.
#include <cstdint>

#include "cmpc_hal/e2e.hpp"

#include <CppUTest/TestHarness.h>

using namespace cmpc::proto;

namespace {
constexpr std::int64_t kPeriod = 10000000;
constexpr std::int64_t kTimeout = 3 * kPeriod;
}  // namespace

TEST_GROUP(E2eCounter) {
  E2eMonitor monitor{kTimeout, kTimeout};
  std::int64_t t = 0;
  std::uint8_t lost = 0;
  RxClass feed(std::uint8_t counter, bool crc_ok = true) {
    t += kPeriod;
    return crc_ok ? monitor.on_frame(counter, t, lost) : monitor.on_corrupted(t);
  }
};

TEST(E2eCounter, InSequenceThroughThreeWraps) {
  std::uint8_t c = 9;
  for (int i = 0; i < 3 * 16 + 5; ++i) {
    CHECK_EQUAL(static_cast<int>(RxClass::Ok), static_cast<int>(feed(c)));
    CHECK_EQUAL(0, lost);
    c = next_counter(c);
  }
  CHECK_EQUAL(53u, monitor.counters().ok);
  CHECK_EQUAL(1u, monitor.counters().resyncs);
  CHECK_EQUAL(0u, monitor.counters().skipped + monitor.counters().repeated + monitor.counters().corrupted);
}

TEST(E2eCounter, NextCounterWrapsAtSixteen) {
  CHECK_EQUAL(0, next_counter(15));
  CHECK_EQUAL(1, next_counter(0));
  CHECK_EQUAL(15, next_counter(14));
}

TEST(E2eCounter, RepeatedAndOld) {
  CHECK(feed(3) == RxClass::Ok);
  CHECK(feed(3) == RxClass::Repeated);
  CHECK(feed(4) == RxClass::Ok);
  CHECK(feed(2) == RxClass::WrongSequence);  // behind the last accepted: old data, out of sequence
  CHECK(feed(5) == RxClass::Ok);             // neither moved the reference
  CHECK_EQUAL(1u, monitor.counters().repeated);
  CHECK_EQUAL(1u, monitor.counters().wrong_sequence);
}

TEST(E2eCounter, SkippedCountsLostAcrossTheWrap) {
  CHECK(feed(14) == RxClass::Ok);
  CHECK(feed(1) == RxClass::Skipped);  // 15 and 0 lost
  CHECK_EQUAL(2, lost);
  CHECK(feed(2) == RxClass::Ok);
  CHECK(feed(2 + kMaxCounterJump) == RxClass::Skipped);
  CHECK_EQUAL(kMaxCounterJump - 1, lost);
  CHECK_EQUAL(2u, monitor.counters().skipped);
  CHECK_EQUAL(static_cast<std::uint64_t>(2 + kMaxCounterJump - 1), monitor.counters().lost);
}

TEST(E2eCounter, JumpBeyondTheMaximumIsAWrongSequence) {
  CHECK(feed(0) == RxClass::Ok);
  CHECK(feed(kMaxCounterJump + 1) == RxClass::WrongSequence);  // a big forward jump, not "repeated"
}

TEST(E2eCounter, CorruptedIsNotTrusted) {
  CHECK(feed(6) == RxClass::Ok);
  CHECK(feed(7, false) == RxClass::Corrupted);
  CHECK(feed(8) == RxClass::Skipped);  // the corrupted frame's data is lost
  CHECK_EQUAL(1, lost);
  CHECK_EQUAL(1u, monitor.counters().corrupted);
}

TEST(E2eCounter, StaleAfterTimeoutThenResync) {
  monitor.reset(0);
  CHECK_FALSE(monitor.poll(kTimeout));       // exactly the timeout: not yet
  CHECK(monitor.poll(kTimeout + 1));         // never arrived: stale
  CHECK_EQUAL(1u, monitor.counters().stale_events);
  CHECK(monitor.poll(kTimeout + 1000));      // still stale, counted once
  CHECK_EQUAL(1u, monitor.counters().stale_events);
  t = kTimeout + 1000;
  CHECK(feed(5) == RxClass::Ok);
  CHECK_FALSE(monitor.stale());
  CHECK(feed(6) == RxClass::Ok);
  t += 4 * kPeriod;                          // a gap: the next frame is stale first, then resyncs
  CHECK(feed(12) == RxClass::Ok);
  CHECK_EQUAL(2u, monitor.counters().stale_events);
  CHECK_EQUAL(2u, monitor.counters().resyncs);
}

TEST(E2eCounter, SporadicMessageNeverStale) {
  E2eMonitor sporadic(0, 0);
  sporadic.reset(0);
  CHECK_FALSE(sporadic.poll(1000000000000));
}

// A sender that restarts within the timeout: its first frame reads as a wrong sequence, the
// second (one after it) resynchronises; a reordered old frame does not.
TEST(E2eCounter, ARestartedSenderIsFollowedAfterTwoFrames) {
  for (std::uint8_t c = 0; c < 5; ++c) CHECK(feed(c) == RxClass::Ok);
  CHECK(feed(0) == RxClass::WrongSequence);  // restarted: 0 after 4
  CHECK(feed(1) == RxClass::Ok);             // continues the new sequence: resync
  CHECK(feed(2) == RxClass::Ok);
  CHECK_EQUAL(1u, monitor.counters().wrong_sequence);
  CHECK_EQUAL(2u, monitor.counters().resyncs);
  CHECK_EQUAL(0u, monitor.counters().repeated);
  // Reordered: 4 arrives before 3; the late 3 is out of sequence and does not move the reference.
  CHECK(feed(4) == RxClass::Skipped);
  CHECK(feed(3) == RxClass::WrongSequence);
  CHECK(feed(5) == RxClass::Ok);
}

// A sporadic message (never stale): after its counter timeout any counter is accepted -- libcanard's
// transfer-ID timeout. Before it, the restarted sender's first command is not obeyed.
TEST(E2eCounter, ASporadicSenderResynchronisesAfterTheCounterTimeout) {
  E2eMonitor sporadic(0, 1000 * 1000000ll);
  sporadic.reset(0);
  std::uint8_t n = 0;
  for (std::uint8_t c = 0; c < 5; ++c) CHECK(sporadic.on_frame(c, 100000000ll * c, n) == RxClass::Ok);
  CHECK(sporadic.on_frame(0, 1400000000ll, n) == RxClass::WrongSequence);  // 1.0 s after the last
  CHECK(sporadic.on_frame(0, 2500000000ll, n) == RxClass::Ok);             // 1.1 s after the last good one
  CHECK_EQUAL(2u, sporadic.counters().resyncs);
  CHECK_FALSE(sporadic.stale());
}
