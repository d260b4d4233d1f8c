// Range-checked number conversions for the host tools' configuration paths: a double read from a
// file, a --set or a flag becomes an integer (a time in ns, a count) only after it is known to be
// finite and inside the integer's range, so no out-of-range double->int conversion (undefined
// behaviour) is ever executed and the error names the key. Header-only, no dependencies.
//
//   std::int64_t ns = cmpc::tools::scaled_integer<std::int64_t>("firmware.budget_us", us, 1e3, 0, kMaxNs);
//   // throws cmpc::tools::NumberError "firmware.budget_us: out of range ..." when us * 1e3 is not
//   // in [0, kMaxNs] (NaN and infinities included)
#pragma once
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <stdexcept>
#include <string>
#include <type_traits>

namespace cmpc::tools {

// A number that cannot be used: what() is "KEY: problem".
class NumberError : public std::runtime_error {
 public:
  NumberError(const std::string& key, const std::string& problem)
      : std::runtime_error(key + ": " + problem), key_(key), problem_(problem) {}
  const std::string& key() const { return key_; }
  const std::string& problem() const { return problem_; }

 private:
  std::string key_;
  std::string problem_;
};

// The shortest of %.17g that still reads like a number a user typed.
inline std::string number_text(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

// True (and `out` set) when v is finite and round(v) lies in [lo, hi]. The comparison is done in
// double against bounds that are exactly representable (or rounded inwards), so the conversion
// that follows is always defined.
template <typename Int>
bool fits_integer(double v, Int lo, Int hi, Int& out) {
  static_assert(std::is_integral<Int>::value, "an integer type");
  if (!std::isfinite(v)) return false;
  const double r = std::nearbyint(v);
  // 2^63 and 2^64 are exact doubles; a double >= the type's max + 1 does not fit.
  const double type_lo = static_cast<double>(std::numeric_limits<Int>::min());
  const double type_hi_plus_one = static_cast<double>(std::numeric_limits<Int>::max() / 2 + 1) * 2.0;
  if (r < type_lo || r >= type_hi_plus_one) return false;
  const Int i = static_cast<Int>(r);
  if (i < lo || i > hi) return false;
  out = i;
  return true;
}

// value * scale rounded to the nearest Int in [lo, hi]; otherwise NumberError naming the key and
// the accepted range in the value's own unit.
template <typename Int>
Int scaled_integer(const std::string& key, double value, double scale, Int lo, Int hi) {
  Int out{};
  if (!std::isfinite(value)) throw NumberError(key, "expected a finite number, got " + number_text(value));
  if (!fits_integer(value * scale, lo, hi, out))
    throw NumberError(key, "out of range [" + number_text(static_cast<double>(lo) / scale) + ", " +
                               number_text(static_cast<double>(hi) / scale) + "]: " + number_text(value));
  return out;
}

// A finite double in [lo, hi], or NumberError naming the key.
inline double checked_real(const std::string& key, double value, double lo, double hi) {
  if (!std::isfinite(value)) throw NumberError(key, "expected a finite number, got " + number_text(value));
  if (value < lo || value > hi)
    throw NumberError(key, "out of range [" + number_text(lo) + ", " + number_text(hi) + "]: " + number_text(value));
  return value;
}

// Text -> finite double (the whole text), or NumberError naming the key.
inline double parse_real(const std::string& key, const std::string& text) {
  errno = 0;
  char* end = nullptr;
  const double d = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || errno == ERANGE || !std::isfinite(d))
    throw NumberError(key, "expected a finite number, got '" + text + "'");
  return d;
}

// Text -> unsigned 64-bit integer (decimal or 0x hex, the whole text, no sign: "-1" does not wrap
// to 2^64 - 1), or NumberError naming the key.
inline std::uint64_t parse_u64(const std::string& key, const std::string& text) {
  const bool digits_only = !text.empty() && text.find_first_not_of("0123456789abcdefABCDEFxX") == std::string::npos &&
                           text[0] >= '0' && text[0] <= '9';
  errno = 0;
  char* end = nullptr;
  const unsigned long long v = digits_only ? std::strtoull(text.c_str(), &end, 0) : 0;
  if (!digits_only || *end != '\0' || errno == ERANGE)
    throw NumberError(key, "expected an integer in [0, 18446744073709551615], got '" + text + "'");
  return static_cast<std::uint64_t>(v);
}

}  // namespace cmpc::tools
