#include "cmpc_bm/semihosting.hpp"

#include "cmpc_bm/format_g17.hpp"
#include "cmpc_bm/stack_paint.hpp"
#include "cmpc_hal/baremetal_port.h"

extern "C" std::uint32_t __stack_bottom[], __stack_top[];

namespace cmpc::bm {

namespace {

constexpr int kSysWrite0 = 0x04;
constexpr int kSysExitExtended = 0x20;
constexpr std::uint32_t kAdpStoppedApplicationExit = 0x20026;

int semihost_call(int op, const void* arg) {
  register int r0 asm("r0") = op;
  register const void* r1 asm("r1") = arg;
  asm volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

}  // namespace

void semihost_write0(const char* s) { semihost_call(kSysWrite0, s); }

void semihost_exit(int status) {
  const std::uint32_t block[2] = {kAdpStoppedApplicationExit, static_cast<std::uint32_t>(status)};
  semihost_call(kSysExitExtended, block);
  for (;;) {
  }
}

void ConsoleOut::put_double(double v) {
  char text[kG17MaxChars];
  format_g17(v, text);
  put(text);
}

void paint_stack() {
  std::uint32_t* sp;
  asm volatile("mov %0, sp" : "=r"(sp));
  for (std::uint32_t* p = __stack_bottom; p < sp - 16; ++p) *p = kStackPaint;
}

std::uint32_t stack_high_water_bytes() {
  const std::uint32_t* p = __stack_bottom;
  while (p < __stack_top && *p == kStackPaint) ++p;
  return static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(__stack_top) - reinterpret_cast<std::uintptr_t>(p));
}

std::uint32_t stack_size_bytes() {
  return static_cast<std::uint32_t>(reinterpret_cast<std::uintptr_t>(__stack_top) -
                                    reinterpret_cast<std::uintptr_t>(__stack_bottom));
}

void report_stack_high_water() {
  ConsoleOut out;
  out.put("# stack_high_water_bytes,");
  out.put_uint(stack_high_water_bytes());
  out.put("\n# stack_region_bytes,");
  out.put_uint(stack_size_bytes());
  out.put('\n');
  out.flush();
}

}  // namespace cmpc::bm

// The test images' port of the board's fault hook (startup.cpp's vectors, main returning,
// operator delete): reported, and the emulator exits with status 254.
extern "C" void cmpc_port_fault(void) {
  cmpc::bm::semihost_write0("# fault: exception taken, main returned or operator delete called\n");
  cmpc::bm::semihost_exit(0xFE);
}
