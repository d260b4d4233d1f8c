// cmpc_tools/checked_number.hpp: a double becomes an integer only when it is finite and in range
// (no out-of-range conversion is ever executed: the host-debug build's float-cast-overflow
// sanitizer would stop the suite), and a refusal names the key.
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include "cmpc_tools/checked_number.hpp"

#include "sim_test_support.hpp"  // last: CppUTest redefines new

using cmpc::tools::NumberError;

namespace {
// The problem text of a refused conversion, or "" when it was accepted.
std::string refusal(const std::string& key, double v, double scale, std::int64_t lo, std::int64_t hi) {
  try {
    (void)cmpc::tools::scaled_integer<std::int64_t>(key, v, scale, lo, hi);
  } catch (const NumberError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST_GROUP(CheckedNumber){};

TEST(CheckedNumber, InRangeValuesRoundToTheNearestInteger) {
  CHECK_EQUAL(50000000LL, cmpc::tools::scaled_integer<std::int64_t>("k", 50.0, 1e6, 0, 3600000000000LL));
  CHECK_EQUAL(1500LL, cmpc::tools::scaled_integer<std::int64_t>("k", 1.4996, 1e3, 0, 10000));
  CHECK_EQUAL(0LL, cmpc::tools::scaled_integer<std::int64_t>("k", 0.0, 1e3, 0, 10));
  // The bounds themselves are accepted.
  CHECK_EQUAL(3600000000000LL, cmpc::tools::scaled_integer<std::int64_t>("k", 3.6e6, 1e6, 0, 3600000000000LL));
  CHECK_EQUAL(-5LL, cmpc::tools::scaled_integer<std::int64_t>("k", -5.0, 1.0, -5, 5));
}

TEST(CheckedNumber, OutOfRangeAndNonFiniteAreRefusedNamingTheKey) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (double v : {1e300, -1e300, inf, -inf, nan, 3.6e6 + 1e-3, -1e-3, 9.3e18, 1.8446744073709552e19}) {
    const std::string why = refusal("firmware.safe_after_stale_ms", v, 1e6, 0, 3600000000000LL);
    CHECK_TEXT(why.rfind("firmware.safe_after_stale_ms: ", 0) == 0, why.c_str());
  }
  // The range is said in the key's own unit.
  STRCMP_EQUAL("firmware.budget_us: out of range [0, 3600000000]: 1e+300",
               refusal("firmware.budget_us", 1e300, 1e3, 0, 3600000000000LL).c_str());
}

TEST(CheckedNumber, FitsIntegerAtTheTypesEdges) {
  std::int64_t i = 7;
  CHECK_FALSE(cmpc::tools::fits_integer<std::int64_t>(9223372036854775808.0, std::numeric_limits<std::int64_t>::min(),
                                                     std::numeric_limits<std::int64_t>::max(), i));
  CHECK_EQUAL(7LL, i);  // untouched on refusal
  CHECK_TRUE(cmpc::tools::fits_integer<std::int64_t>(-9223372036854775808.0, std::numeric_limits<std::int64_t>::min(),
                                                    std::numeric_limits<std::int64_t>::max(), i));
  CHECK_TRUE(i == std::numeric_limits<std::int64_t>::min());
  std::uint64_t u = 0;
  CHECK_FALSE(cmpc::tools::fits_integer<std::uint64_t>(18446744073709551616.0, 0, std::numeric_limits<std::uint64_t>::max(), u));
  CHECK_FALSE(cmpc::tools::fits_integer<std::uint64_t>(-1.0, 0, std::numeric_limits<std::uint64_t>::max(), u));
  CHECK_TRUE(cmpc::tools::fits_integer<std::uint64_t>(18446744073709549568.0, 0, std::numeric_limits<std::uint64_t>::max(), u));
  CHECK_TRUE(u == 18446744073709549568ull);
  std::uint32_t w = 0;
  CHECK_FALSE(cmpc::tools::fits_integer<std::uint32_t>(4294967296.0, 0, 0xFFFFFFFFu, w));
  CHECK_TRUE(cmpc::tools::fits_integer<std::uint32_t>(4294967295.0, 0, 0xFFFFFFFFu, w));
  CHECK_EQUAL(0xFFFFFFFFu, w);
  std::int32_t s = 0;
  CHECK_FALSE(cmpc::tools::fits_integer<std::int32_t>(2147483648.0, -5, 5, s));
  CHECK_FALSE(cmpc::tools::fits_integer<std::int32_t>(6.0, -5, 5, s));
}

TEST(CheckedNumber, TextMustBeOneFiniteNumber) {
  DOUBLES_EQUAL(12.5, cmpc::tools::parse_real("k", "12.5"), 0.0);
  DOUBLES_EQUAL(-1e-3, cmpc::tools::parse_real("k", "-1e-3"), 0.0);
  for (const char* bad : {"", "nan", "inf", "-inf", "1e400", "12.5x", " ", "0x", "--1"}) {
    bool refused = false;
    try {
      (void)cmpc::tools::parse_real("plant.noise", bad);
    } catch (const NumberError& e) {
      refused = std::string(e.what()).rfind("plant.noise: ", 0) == 0;
    }
    CHECK_TEXT(refused, bad);
  }
  DOUBLES_EQUAL(3.0, cmpc::tools::checked_real("k", 3.0, 0.0, 3.0), 0.0);
  bool refused = false;
  try {
    (void)cmpc::tools::checked_real("plant.bias0", 1e9, -100.0, 100.0);
  } catch (const NumberError& e) {
    refused = std::string(e.what()) == "plant.bias0: out of range [-100, 100]: 1000000000";
  }
  CHECK_TRUE(refused);
}

TEST(CheckedNumber, UnsignedTextNeverWraps) {
  CHECK_TRUE(cmpc::tools::parse_u64("s", "18446744073709551615") == 18446744073709551615ull);
  CHECK_TRUE(cmpc::tools::parse_u64("s", "0x10") == 16u);
  CHECK_TRUE(cmpc::tools::parse_u64("s", "0") == 0u);
  for (const char* bad : {"-1", "18446744073709551616", "1e3", "1.5", "", " 1", "+1", "0x", "x1"}) {
    bool refused = false;
    try {
      (void)cmpc::tools::parse_u64("--fault-seed", bad);
    } catch (const NumberError& e) {
      refused = std::string(e.what()).rfind("--fault-seed: ", 0) == 0;
    }
    CHECK_TEXT(refused, bad);
  }
}
