// The fixed-rate scheduler on a fake clock: releases on exact absolute periods, overruns counted,
// no catch-up burst after a stall (missed periods counted, the schedule re-anchors on the latest
// due release), consecutive overruns reset by a tick in time.
#include <cstdint>

#include "cmpc_fw/scheduler.hpp"
#include "cmpc_hal/fake_clock.hpp"

#include <CppUTest/TestHarness.h>

namespace {
constexpr std::int64_t kPeriod = 10000000;  // 10 ms
}

TEST_GROUP(Scheduler){};

TEST(Scheduler, ReleasesOnExactPeriods) {
  cmpc::hal::FakeClock clock(123);
  cmpc::fw::FixedRateScheduler s;
  CHECK(s.configure(kPeriod, 0));
  s.start(clock.now_ns());
  for (std::int64_t k = 0; k < 1000; ++k) {
    LONGS_EQUAL(k, s.wait(clock));
    // Exact: start + k * period, no accumulated jitter even with work inside the period.
    CHECK_EQUAL(123 + k * kPeriod, clock.now_ns());
    clock.advance(kPeriod / 3 + k % 7);
    CHECK_FALSE(s.finish(clock.now_ns()));
  }
  CHECK_EQUAL(1000u, s.counters().releases);
  CHECK_EQUAL(0u, s.counters().overruns);
  CHECK_EQUAL(0u, s.counters().missed_periods);
}

TEST(Scheduler, OverrunsAreCountedAndConsecutiveResets) {
  cmpc::hal::FakeClock clock(0);
  cmpc::fw::FixedRateScheduler s;
  CHECK(s.configure(kPeriod, kPeriod / 2));  // budget: half the period
  s.start(0);
  const std::int64_t work[] = {1, 6, 7, 1, 6, 6, 6, 2};  // ms
  const bool late[] = {false, true, true, false, true, true, true, false};
  const unsigned consecutive[] = {0, 1, 2, 0, 1, 2, 3, 0};
  for (int i = 0; i < 8; ++i) {
    s.wait(clock);
    clock.advance(work[i] * 1000000);
    CHECK_EQUAL(late[i], s.finish(clock.now_ns()));
    CHECK_EQUAL(consecutive[i], s.counters().consecutive_overruns);
  }
  CHECK_EQUAL(5u, s.counters().overruns);
  CHECK_EQUAL(0u, s.counters().missed_periods);
}

TEST(Scheduler, NoCatchUpBurstAfterAStall) {
  cmpc::hal::FakeClock clock(0);
  cmpc::fw::FixedRateScheduler s;
  CHECK(s.configure(kPeriod, 0));
  s.start(0);
  LONGS_EQUAL(0, s.wait(clock));
  clock.advance(35 * 1000000);  // a 35 ms stall inside tick 0
  CHECK(s.finish(clock.now_ns()));
  // Releases 1 and 2 passed during the stall: they are skipped, not run back to back. Release 3
  // (30 ms) is the latest due one and runs at once.
  LONGS_EQUAL(3, s.wait(clock));
  CHECK_EQUAL(35 * 1000000, clock.now_ns());
  CHECK_EQUAL(2u, s.counters().missed_periods);
  clock.advance(1000000);
  CHECK_FALSE(s.finish(clock.now_ns()));  // ends at 36 ms, before release 3's deadline (40 ms)
  LONGS_EQUAL(4, s.wait(clock));
  CHECK_EQUAL(40 * 1000000, clock.now_ns());
}

TEST(Scheduler, ScheduleStaysOnTheGridAfterAStall) {
  cmpc::hal::FakeClock clock(0);
  cmpc::fw::FixedRateScheduler s;
  CHECK(s.configure(kPeriod, 0));
  s.start(0);
  s.wait(clock);
  clock.advance(52 * 1000000);
  s.finish(clock.now_ns());
  LONGS_EQUAL(5, s.wait(clock));  // 50 ms is the latest due release
  s.finish(clock.now_ns());
  for (std::int64_t k = 6; k < 20; ++k) {
    LONGS_EQUAL(k, s.wait(clock));
    CHECK_EQUAL(k * kPeriod, clock.now_ns());  // back on exact periods, one release each
    CHECK_FALSE(s.finish(clock.now_ns()));
  }
  CHECK_EQUAL(4u, s.counters().missed_periods);
  CHECK_EQUAL(16u, s.counters().releases);
}

TEST(Scheduler, RejectsANonPositivePeriod) {
  cmpc::fw::FixedRateScheduler s;
  CHECK_FALSE(s.configure(0, 0));
  CHECK_FALSE(s.configure(-5, 0));
}
