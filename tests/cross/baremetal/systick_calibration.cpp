#include "cmpc_bm/semihosting.hpp"
#include "cmpc_bm/systick.hpp"

namespace cmpc::bm {

bool systick_calibrate(ConsoleOut& out) {
  constexpr std::uint32_t kIterations = 1000000;
  std::uint32_t n = kIterations;
  const std::uint32_t start = systick_now();
  asm volatile(
      "1: subs %0, %0, #1\n"
      "   bne 1b\n"
      : "+r"(n)
      :
      : "cc");
  const std::uint32_t stop = systick_now();
  const std::uint32_t measured = systick_elapsed(start, stop) * kInstructionsPerCount;
  const std::uint32_t expected = 2u * kIterations;
  out.put("# calibration,loop_instructions,");
  out.put_uint(expected);
  out.put(",measured,");
  out.put_uint(measured);
  out.put('\n');
  const std::uint32_t diff = measured > expected ? measured - expected : expected - measured;
  return diff <= 4 * kInstructionsPerCount;
}

}  // namespace cmpc::bm
