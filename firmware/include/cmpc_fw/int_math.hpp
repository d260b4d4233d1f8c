// 64-bit integer division without the runtime library: on 32-bit targets `/` and `%` on 64-bit
// operands call libgcc's __aeabi_ldivmod / __aeabi_uldivmod, which bring unwinding tables into an
// image that must have none. The loop's hot path avoids 64-bit division altogether; the rare
// paths (re-anchoring after a stall, configuration) use this shift-and-subtract division:
// at most 64 steps, no table, no allocation.
#pragma once
#include <cstdint>

namespace cmpc::fw {

struct U64DivMod {
  std::uint64_t quotient = 0;
  std::uint64_t remainder = 0;
};

// n / d and n % d; d == 0 gives {0, n} (callers check d > 0 first).
constexpr U64DivMod divmod_u64(std::uint64_t n, std::uint64_t d) {
  U64DivMod r;
  if (d == 0) {
    r.remainder = n;
    return r;
  }
  if ((n >> 32) == 0 && (d >> 32) == 0) {  // the common case: one 32-bit hardware division
    const auto n32 = static_cast<std::uint32_t>(n), d32 = static_cast<std::uint32_t>(d);
    r.quotient = n32 / d32;
    r.remainder = n32 % d32;
    return r;
  }
  for (int bit = 63; bit >= 0; --bit) {
    r.remainder = (r.remainder << 1) | ((n >> bit) & 1u);
    if (r.remainder >= d) {
      r.remainder -= d;
      r.quotient |= std::uint64_t{1} << bit;
    }
  }
  return r;
}

}  // namespace cmpc::fw
