// The loop's division-free pieces against the plain operators: divmod_u64 (the scheduler's
// re-anchoring, configure's counter phase) on edge and pseudo-random operands, and the
// compute histogram's bins and quantiles for the host and the target storage.
#include <cstdint>

#include "cmpc_fw/compute_stats.hpp"
#include "cmpc_fw/int_math.hpp"

#include <CppUTest/TestHarness.h>

namespace {
// xorshift64: reproducible operands spread over every magnitude.
std::uint64_t next(std::uint64_t& s) {
  s ^= s << 13;
  s ^= s >> 7;
  s ^= s << 17;
  return s;
}
void check_one(std::uint64_t n, std::uint64_t d) {
  const cmpc::fw::U64DivMod r = cmpc::fw::divmod_u64(n, d);
  CHECK_EQUAL(n / d, r.quotient);
  CHECK_EQUAL(n % d, r.remainder);
}
}  // namespace

TEST_GROUP(IntMath){};

TEST(IntMath, DivmodMatchesTheOperatorsOnEdges) {
  const std::uint64_t edges[] = {0u, 1u, 2u, 3u, 999u, 1000u, 0xFFFFFFFFull, 0x100000000ull, 0x100000001ull,
                                 10000000u, 0x7FFFFFFFFFFFFFFFull, 0xFFFFFFFFFFFFFFFFull};
  for (std::uint64_t n : edges)
    for (std::uint64_t d : edges)
      if (d != 0) check_one(n, d);
}

TEST(IntMath, DivmodMatchesTheOperatorsOnRandomOperands) {
  std::uint64_t s = 0x9E3779B97F4A7C15ull;
  for (int i = 0; i < 20000; ++i) {
    const std::uint64_t n = next(s) >> (next(s) % 64);
    std::uint64_t d = next(s) >> (next(s) % 64);
    if (d == 0) d = 1;
    check_one(n, d);
  }
}

TEST(IntMath, DivmodByZeroIsDefined) {
  const cmpc::fw::U64DivMod r = cmpc::fw::divmod_u64(42, 0);
  CHECK_EQUAL(0u, r.quotient);
  CHECK_EQUAL(42u, r.remainder);
}

TEST(IntMath, HostHistogramKeepsMicrosecondBins) {
  cmpc::fw::ComputeStats cs;
  for (std::int64_t i = 1; i <= 100; ++i) cs.add(i * 1000 + 1);  // 1.001 .. 100.001 us
  CHECK_EQUAL(100u, cs.count());
  CHECK_EQUAL(100001, cs.max_ns());
  CHECK_EQUAL(51000, cs.quantile_ns(0.5));  // the 50th sample (50.001 us) is in [50, 51) us
  CHECK_EQUAL(100001, cs.quantile_ns(1.0));  // the top bin's edge is past the max: the max
}

TEST(IntMath, TargetHistogramBinsAndOverflow) {
  using S = cmpc::fw::TargetComputeStats;
  CHECK(sizeof(S) < 1024);
  S cs;
  cs.add(-5);            // clamped to 0
  cs.add(150000);        // bin 1: [100, 200) us
  cs.add(S::kRangeNs);   // the overflow bin
  cs.add(5000000000LL);  // beyond 32 bits: the overflow bin, max kept exactly
  CHECK_EQUAL(4u, cs.count());
  CHECK_EQUAL(5000000000LL, cs.max_ns());
  CHECK_EQUAL(100000, cs.quantile_ns(0.0));
  CHECK_EQUAL(200000, cs.quantile_ns(0.34));
  CHECK_EQUAL(5000000000LL, cs.quantile_ns(0.99));
}
