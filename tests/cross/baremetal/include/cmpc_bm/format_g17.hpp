// printf("%.17g")'s text for a double, without printf: newlib-nano's printf family needs malloc,
// and %.17g is what the host simulator writes, so equal doubles give equal text on both sides.
// Exact: the binary value is expanded into a big integer times a power of ten and rounded to 17
// significant digits half-to-even, as glibc does. Portable C++ (tests/cross checks it against the
// host's snprintf); all storage on the stack (about 0.75 KB).
#pragma once
#include <cstdint>
#include <cstring>

namespace cmpc::bm {

inline constexpr int kG17MaxChars = 32;  // "-1.2345678901234567e-308" + NUL fits

namespace detail {

// Little-endian base-2^16 integer big enough for m * 5^1074 (m < 2^53): 2547 bits. 16-bit limbs
// keep every product and quotient in 32 bits: no 64-bit division, so no libgcc __udivmoddi4 (whose
// object brings an unwinding-table entry into the image).
struct BigUint {
  static constexpr int kLimbs = 162;
  std::uint16_t limb[kLimbs];
  int size = 0;

  void mul_small(std::uint32_t f) {  // f < 2^16
    std::uint32_t carry = 0;
    for (int i = 0; i < size; ++i) {
      const std::uint32_t p = static_cast<std::uint32_t>(limb[i]) * f + carry;
      limb[i] = static_cast<std::uint16_t>(p & 0xFFFFu);
      carry = p >> 16;
    }
    while (carry != 0) {
      limb[size++] = static_cast<std::uint16_t>(carry & 0xFFFFu);
      carry >>= 16;
    }
  }
  // Divides by d < 2^16 in place, returns the remainder.
  std::uint32_t div_small(std::uint32_t d) {
    std::uint32_t rem = 0;
    for (int i = size - 1; i >= 0; --i) {
      const std::uint32_t cur = (rem << 16) | limb[i];
      limb[i] = static_cast<std::uint16_t>(cur / d);
      rem = cur % d;
    }
    while (size > 0 && limb[size - 1] == 0) --size;
    return rem;
  }
};

inline char* put_str(char* p, const char* s) {
  while (*s) *p++ = *s++;
  return p;
}

}  // namespace detail

// Writes the text of %.17g for v and a NUL into out[kG17MaxChars]; returns the text's length.
inline int format_g17(double v, char* out) {
  using detail::BigUint;
  std::uint64_t bits = 0;
  std::memcpy(&bits, &v, sizeof bits);
  const bool negative = (bits >> 63) != 0;
  const int biased = static_cast<int>((bits >> 52) & 0x7FF);
  const std::uint64_t fraction = bits & ((std::uint64_t{1} << 52) - 1);
  char* p = out;
  if (negative) *p++ = '-';
  if (biased == 0x7FF) {
    p = detail::put_str(p, fraction != 0 ? "nan" : "inf");
    *p = '\0';
    return static_cast<int>(p - out);
  }
  if (biased == 0 && fraction == 0) {
    *p++ = '0';
    *p = '\0';
    return static_cast<int>(p - out);
  }
  // v = m 2^e2 exactly.
  const std::uint64_t m = biased == 0 ? fraction : (fraction | (std::uint64_t{1} << 52));
  const int e2 = biased == 0 ? -1074 : biased - 1075;

  // v = B 10^d exactly: B = m 2^e2 (e2 >= 0, d = 0) or B = m 5^-e2 (d = e2, since 2^e2 = 5^-e2 10^e2).
  BigUint b;
  b.size = 0;
  for (std::uint64_t r = m; r != 0; r >>= 16) b.limb[b.size++] = static_cast<std::uint16_t>(r & 0xFFFFu);
  int d = 0;
  if (e2 >= 0) {
    for (int left = e2; left > 0; left -= 15) b.mul_small(std::uint32_t{1} << (left < 15 ? left : 15));
  } else {
    int left = -e2;
    for (; left >= 6; left -= 6) b.mul_small(15625u);  // 5^6
    std::uint32_t f = 1;
    for (; left > 0; --left) f *= 5;
    if (f != 1) b.mul_small(f);
    d = e2;
  }

  // Decimal digits of B, least significant chunk of four first (at most 767 digits).
  std::uint16_t chunk[200];
  int chunks = 0;
  while (b.size > 0) chunk[chunks++] = static_cast<std::uint16_t>(b.div_small(10000u));

  // The first 18 digits and whether any digit after them is non-zero.
  char digit[18];
  int have = 0, total = 0;
  bool sticky = false;
  for (int c = chunks - 1; c >= 0; --c) {
    char text[4];
    std::uint32_t x = chunk[c];
    for (int i = 3; i >= 0; --i) {
      text[i] = static_cast<char>('0' + x % 10);
      x /= 10;
    }
    int i = 0;
    if (c == chunks - 1)
      while (i < 3 && text[i] == '0') ++i;  // no leading zeros (B > 0)
    for (; i < 4; ++i, ++total) {
      if (have < 18)
        digit[have++] = text[i];
      else if (text[i] != '0')
        sticky = true;
    }
  }
  int exp10 = total - 1 + d;  // v = d0.d1d2... 10^exp10
  while (have < 18) digit[have++] = '0';
  // Round to 17 digits, half to even on the exact value.
  const int r = digit[17] - '0';
  const bool up = r > 5 || (r == 5 && (sticky || ((digit[16] - '0') & 1) != 0));
  if (up) {
    int i = 16;
    while (i >= 0 && digit[i] == '9') digit[i--] = '0';
    if (i >= 0) {
      ++digit[i];
    } else {  // 99...9 rounded up to 10...0
      digit[0] = '1';
      ++exp10;
    }
  }
  int last = 16;  // %g drops trailing zeros
  while (last > 0 && digit[last] == '0') --last;

  if (exp10 < -4 || exp10 >= 17) {
    *p++ = digit[0];
    if (last > 0) {
      *p++ = '.';
      for (int i = 1; i <= last; ++i) *p++ = digit[i];
    }
    *p++ = 'e';
    *p++ = exp10 < 0 ? '-' : '+';
    const int ae = exp10 < 0 ? -exp10 : exp10;
    if (ae >= 100) *p++ = static_cast<char>('0' + ae / 100);
    *p++ = static_cast<char>('0' + (ae / 10) % 10);
    *p++ = static_cast<char>('0' + ae % 10);
  } else if (exp10 >= 0) {
    for (int i = 0; i <= exp10; ++i) *p++ = digit[i];
    if (last > exp10) {
      *p++ = '.';
      for (int i = exp10 + 1; i <= last; ++i) *p++ = digit[i];
    }
  } else {
    *p++ = '0';
    *p++ = '.';
    for (int i = 0; i < -exp10 - 1; ++i) *p++ = '0';
    for (int i = 0; i <= last; ++i) *p++ = digit[i];
  }
  *p = '\0';
  return static_cast<int>(p - out);
}

}  // namespace cmpc::bm
