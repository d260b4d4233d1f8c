// The MPS2 FPGA boards as QEMU emulates them (AN500: Cortex-M7, AN386: Cortex-M4F): a 25 MHz
// system clock, SysTick, the CMSDK APB watchdog at 0x40008000. They have no CAN controller.
#pragma once
#include <cstdint>

namespace cmpc::board {

inline constexpr std::uint32_t kClockHz = 25000000;                 // SYSCLK
inline constexpr std::uint32_t kNsPerClock = 1000000000u / kClockHz;  // 40 ns

namespace systick {
inline volatile std::uint32_t& csr() { return *reinterpret_cast<volatile std::uint32_t*>(0xE000E010u); }
inline volatile std::uint32_t& rvr() { return *reinterpret_cast<volatile std::uint32_t*>(0xE000E014u); }
inline volatile std::uint32_t& cvr() { return *reinterpret_cast<volatile std::uint32_t*>(0xE000E018u); }
// Free-running 24-bit down counter on the processor clock, no interrupt.
inline void start() {
  csr() = 0;
  rvr() = 0x00FFFFFFu;
  cvr() = 0;
  csr() = 0x5u;  // CLKSOURCE = processor clock, ENABLE
}
inline std::uint32_t now() { return cvr(); }
// Counts from `start` to `stop` (the counter runs down and wraps at 2^24: an interval must stay
// below 2^24 counts, 0.67 s at 25 MHz).
inline std::uint32_t elapsed(std::uint32_t start_count, std::uint32_t stop_count) {
  return (start_count - stop_count) & 0x00FFFFFFu;
}
}  // namespace systick

// Starts SysTick and the watchdog (a reset after 2 x watchdog_ms without a kick).
void board_init(std::uint32_t watchdog_ms);

}  // namespace cmpc::board
