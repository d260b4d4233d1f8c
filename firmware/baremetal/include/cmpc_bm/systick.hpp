// The Cortex-M SysTick timer as an instruction counter. Under `qemu-system-arm -icount shift=0`
// virtual time advances 1 ns per executed instruction, and SysTick on the processor clock counts
// at the board's clock rate, so one count is 1e9 / clock_hz instructions (40 on the 25 MHz MPS2
// boards). main() checks that rate on a loop of known length before using it.
#pragma once
#include <cstdint>

namespace cmpc::bm {

inline constexpr std::uint32_t kBoardClockHz = 25000000;  // MPS2 SYSCLK (AN500, AN386)
inline constexpr std::uint32_t kInstructionsPerCount = 1000000000u / kBoardClockHz;

namespace systick_reg {
inline volatile std::uint32_t& csr() { return *reinterpret_cast<volatile std::uint32_t*>(0xE000E010u); }
inline volatile std::uint32_t& rvr() { return *reinterpret_cast<volatile std::uint32_t*>(0xE000E014u); }
inline volatile std::uint32_t& cvr() { return *reinterpret_cast<volatile std::uint32_t*>(0xE000E018u); }
}  // namespace systick_reg

// Free-running 24-bit down counter on the processor clock, no interrupt.
inline void systick_start() {
  systick_reg::csr() = 0;
  systick_reg::rvr() = 0x00FFFFFFu;
  systick_reg::cvr() = 0;
  systick_reg::csr() = 0x5u;  // CLKSOURCE = processor clock, ENABLE
}
inline std::uint32_t systick_now() { return systick_reg::cvr(); }
// Counts from `start` to `stop` (the counter runs down and wraps at 2^24: an interval must stay
// below 2^24 counts, 671 M instructions at 40 per count).
inline std::uint32_t systick_elapsed(std::uint32_t start, std::uint32_t stop) {
  return (start - stop) & 0x00FFFFFFu;
}

class ConsoleOut;
// Measures a loop of a known instruction count (2 per iteration: subs, bne) with SysTick and prints
// "# calibration,loop_instructions,<expected>,measured,<measured>"; true when the conversion
// reproduces it to 4 counts.
bool systick_calibrate(ConsoleOut& out);

}  // namespace cmpc::bm
