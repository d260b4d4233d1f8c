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
  E2eMonitor monitor{kTimeout};
  std::int64_t t = 0;
  std::uint8_t lost = 0;
  RxClass feed(std::uint8_t counter, bool crc_ok = true) {
    t += kPeriod;
    return monitor.on_frame(crc_ok, counter, t, lost);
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
  CHECK(feed(2) == RxClass::Repeated);  // behind the last accepted: old data
  CHECK(feed(5) == RxClass::Ok);        // the repeats did not move the reference
  CHECK_EQUAL(2u, monitor.counters().repeated);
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

TEST(E2eCounter, JumpBeyondTheMaximumReadsAsOld) {
  CHECK(feed(0) == RxClass::Ok);
  CHECK(feed(kMaxCounterJump + 1) == RxClass::Repeated);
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
  E2eMonitor sporadic(0);
  sporadic.reset(0);
  CHECK_FALSE(sporadic.poll(1000000000000));
}
