// The Cortex-M SysTick timer as an instruction counter (the board's SysTick access,
// firmware/baremetal/boards/mps2/mps2_board.hpp). Under `qemu-system-arm -icount shift=0` virtual
// time advances 1 ns per executed instruction, and SysTick on the processor clock counts at the
// board's clock rate, so one count is 1e9 / clock_hz instructions (40 on the 25 MHz MPS2 boards).
// main() checks that rate on a loop of known length before using it.
#pragma once
#include <cstdint>

#include "mps2_board.hpp"

namespace cmpc::bm {

inline constexpr std::uint32_t kInstructionsPerCount = board::kNsPerClock;

inline void systick_start() { board::systick::start(); }
inline std::uint32_t systick_now() { return board::systick::now(); }
// Counts from `start` to `stop` (wraps at 2^24: an interval must stay below 2^24 counts, 671 M
// instructions at 40 per count).
inline std::uint32_t systick_elapsed(std::uint32_t start, std::uint32_t stop) { return board::systick::elapsed(start, stop); }

class ConsoleOut;
// Measures a loop of a known instruction count (2 per iteration: subs, bne) with SysTick and prints
// "# calibration,loop_instructions,<expected>,measured,<measured>"; true when the conversion
// reproduces it to 4 counts.
bool systick_calibrate(ConsoleOut& out);

}  // namespace cmpc::bm
