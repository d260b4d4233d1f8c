// The hal/baremetal port of the MPS2 boards (baremetal_port.h): the timer is SysTick extended to
// 64 bits (read at least every 2^24 counts, 0.67 s: the loop reads it every tick), the watchdog is
// the CMSDK APB watchdog, a fault resets the processor (SCB AIRCR.SYSRESETREQ). The boards have no
// CAN controller, so the CAN side reports the interface down (cmpc_port_can_init fails): the loop
// then runs in its bus-off state, sends nothing and retries recovery, which is what it does on a
// board whose transceiver is dead. A board with CAN puts its FDCAN/bxCAN driver behind the same
// functions (docs/integration.md, "A new board").
#include "cmpc_hal/baremetal_port.h"
#include "mps2_board.hpp"

namespace {

// CMSDK APB watchdog registers (ARM DDI 0479, the Cortex-M System Design Kit).
volatile std::uint32_t& wdog(std::uint32_t offset) {
  return *reinterpret_cast<volatile std::uint32_t*>(0x40008000u + offset);
}
constexpr std::uint32_t kWdogLoad = 0x000, kWdogCtrl = 0x008, kWdogIntClr = 0x00C, kWdogLock = 0xC00;
constexpr std::uint32_t kWdogUnlock = 0x1ACCE551u;

std::uint64_t g_counts = 0;  // SysTick counts since board_init
std::uint32_t g_last = 0;

}  // namespace

namespace cmpc::board {

void board_init(std::uint32_t watchdog_ms) {
  systick::start();
  g_last = systick::now();
  wdog(kWdogLock) = kWdogUnlock;
  wdog(kWdogLoad) = watchdog_ms * (kClockHz / 1000u);  // counts to the first timeout
  wdog(kWdogCtrl) = 0x3u;                               // INTEN | RESEN: the second timeout resets
  wdog(kWdogLock) = 0;
}

}  // namespace cmpc::board

extern "C" {

int cmpc_port_can_init(uint32_t) { return -1; }
int cmpc_port_can_tx(const cmpc_port_frame*) { return -1; }
int cmpc_port_can_rx(cmpc_port_frame*) { return 0; }
int cmpc_port_can_set_filter(uint8_t, uint32_t, uint32_t, uint8_t) { return -1; }
int cmpc_port_can_filters_clear(void) { return -1; }
void cmpc_port_can_get_status(cmpc_port_can_status* status) {
  status->state = CMPC_PORT_CAN_DOWN;
  status->rx_overruns = 0;
  status->tx_errors = 0;
  status->rx_errors = 0;
}
int cmpc_port_can_restart(void) { return -1; }

int64_t cmpc_port_timer_now_ns(void) {
  const std::uint32_t v = cmpc::board::systick::now();
  g_counts += cmpc::board::systick::elapsed(g_last, v);
  g_last = v;
  return static_cast<int64_t>(g_counts * cmpc::board::kNsPerClock);
}
// No interrupt is enabled, so WFI would never wake: the wait polls.
void cmpc_port_idle(void) {}

void cmpc_port_watchdog_kick(void) {
  wdog(kWdogLock) = kWdogUnlock;
  wdog(kWdogIntClr) = 1;  // clears the interrupt and reloads the counter
  wdog(kWdogLock) = 0;
}

void cmpc_port_fault(void) {
  asm volatile("dsb" ::: "memory");
  *reinterpret_cast<volatile std::uint32_t*>(0xE000ED0Cu) = 0x05FA0004u;  // AIRCR: VECTKEY | SYSRESETREQ
  for (;;) {
  }
}

}  // extern "C"
