// Stack high-water mark: the stack region below the current frame is filled with a pattern at
// start-up; after main() the lowest overwritten word gives the deepest the stack ever went.
#pragma once
#include <cstdint>

namespace cmpc::bm {

inline constexpr std::uint32_t kStackPaint = 0xA5C3A5C3u;

// Paints [__stack_bottom, sp - 64): the caller's own frame and a margin stay untouched.
void paint_stack();
// Bytes from the top of the stack to its lowest overwritten word.
std::uint32_t stack_high_water_bytes();
std::uint32_t stack_size_bytes();
// Prints "# stack_high_water_bytes,<n>" and "# stack_region_bytes,<n>".
void report_stack_high_water();

}  // namespace cmpc::bm
