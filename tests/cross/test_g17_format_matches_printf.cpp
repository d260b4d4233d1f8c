// firmware/baremetal's own %.17g (the bare-metal image cannot use printf) against the C library's
// snprintf: special values, boundaries of the fixed/exponent switch, halfway cases, and random bit
// patterns and random values in the ranges the image prints (ZMP in m, time in s).
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>

#include "cmpc_bm/format_g17.hpp"
#include "cmpc_tools/splitmix64.hpp"

#include <CppUTest/TestHarness.h>

namespace {

int mismatches = 0;

void check(double v) {
  char want[64], got[cmpc::bm::kG17MaxChars];
  std::snprintf(want, sizeof want, "%.17g", v);
  const int n = cmpc::bm::format_g17(v, got);
  if (std::strcmp(want, got) != 0 || n != static_cast<int>(std::strlen(want))) {
    if (++mismatches <= 10) std::printf("format_g17 mismatch: printf %s, ours %s\n", want, got);
  }
}

double from_bits(std::uint64_t b) {
  double v;
  std::memcpy(&v, &b, sizeof v);
  return v;
}

}  // namespace

TEST_GROUP(FormatG17) {
  void setup() override { mismatches = 0; }
};

TEST(FormatG17, SpecialAndBoundaryValues) {
  const double lim[] = {0.0, -0.0, 1.0, -1.0, 0.1, 0.5, 1e-5, 1e-4, 9.9999999999999995e-5, 1e16, 1e17,
                        99999999999999999.0, 123456789012345678.0, 0.01, 1.3, 1.29,
                        std::numeric_limits<double>::min(), std::numeric_limits<double>::max(),
                        std::numeric_limits<double>::denorm_min(), std::numeric_limits<double>::epsilon(),
                        std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
                        9007199254740993.0, 0.30000000000000004};
  for (double v : lim) check(v);
  for (int e = -320; e <= 308; ++e) {
    check(std::pow(10.0, e));
    check(std::nextafter(std::pow(10.0, e), 0.0));
    check(std::nextafter(std::pow(10.0, e), std::numeric_limits<double>::infinity()));
  }
  LONGS_EQUAL(0, mismatches);
}

TEST(FormatG17, RandomBitPatternsAndValues) {
  cmpc::tools::SplitMix64 rng(20261215);
  for (int i = 0; i < 20000; ++i) {
    const double v = from_bits(rng.next());
    if (!std::isnan(v)) check(v);
    check(rng.uniform(-0.2, 0.2));                        // ZMP, m
    check(static_cast<double>(rng.integer(0, 400)) * 0.01);  // t = k dt, s
  }
  LONGS_EQUAL(0, mismatches);
}
