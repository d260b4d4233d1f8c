// Reset to main() on the MPS2 boards (AN500 Cortex-M7, AN386 Cortex-M4F): vector table at 0x0, FPU
// on before any floating-point instruction, .data copied from flash, .bss zeroed, static
// constructors run, then main(), which never returns (a return is a fault). Every fault vector
// ends in the port's cmpc_port_fault(): a board resets or halts there, the test images report it.
#include <cstdint>

#include "cmpc_hal/baremetal_port.h"

extern "C" {
// Linker script symbols (mps2.ld).
extern std::uint32_t __data_load[], __data_start[], __data_end[], __bss_start[], __bss_end[];
extern std::uint32_t __stack_top[];
extern void (*__init_array_start[])();
extern void (*__init_array_end[])();

void Reset_Handler();
void cmpc_bm_init();
}

// The first instructions after reset, in assembly so that the compiler can place no VFP
// instruction before CPACR grants CP10/CP11 (QEMU, like the silicon, traps it otherwise); main
// is called from here too (C++ code may not call main).
asm(R"(
  .syntax unified
  .thumb
  .section .text.Reset_Handler,"ax",%progbits
  .global Reset_Handler
  .type Reset_Handler, %function
  .thumb_func
Reset_Handler:
  ldr r0, =0xE000ED88
  ldr r1, [r0]
  orr r1, r1, #(0xF << 20)
  str r1, [r0]
  dsb
  isb
  bl cmpc_bm_init
  bl main
  b cmpc_port_fault
  .ltorg
  .size Reset_Handler, . - Reset_Handler
)");

namespace {

void fault_handler() { cmpc_port_fault(); }

using Vector = void (*)();

}  // namespace

// Cortex-M vector table: initial SP, reset, NMI, HardFault, MemManage, BusFault, UsageFault, then
// reserved entries and the system handlers. No interrupt is enabled, so there is no IRQ vector.
extern "C" __attribute__((section(".isr_vector"), used)) const Vector cmpc_bm_vectors[16] = {
    reinterpret_cast<Vector>(__stack_top), Reset_Handler, fault_handler, fault_handler,
    fault_handler, fault_handler, fault_handler, nullptr, nullptr, nullptr, nullptr,
    fault_handler, fault_handler, nullptr, fault_handler, fault_handler};

extern "C" void cmpc_bm_init() {
  for (std::uint32_t *src = __data_load, *dst = __data_start; dst < __data_end;) *dst++ = *src++;
  for (std::uint32_t* dst = __bss_start; dst < __bss_end;) *dst++ = 0;
  for (void (**f)() = __init_array_start; f < __init_array_end; ++f) (*f)();
}
