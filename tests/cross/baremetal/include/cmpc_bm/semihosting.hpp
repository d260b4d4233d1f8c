// ARM semihosting (the debugger/QEMU services behind `bkpt 0xAB`): text output and the exit code.
#pragma once
#include <cstdint>

namespace cmpc::bm {

// SYS_WRITE0: writes a NUL-terminated string to the host's console.
void semihost_write0(const char* s);
// SYS_EXIT_EXTENDED with ADP_Stopped_ApplicationExit: the emulator exits with `status`.
[[noreturn]] void semihost_exit(int status);

// Line output through a small buffer, so that a semihosting trap carries many lines.
class ConsoleOut {
 public:
  void put(const char* s) {
    while (*s) {
      if (len_ == kSize - 1) flush();
      buf_[len_++] = *s++;
    }
  }
  void put(char c) {
    if (len_ == kSize - 1) flush();
    buf_[len_++] = c;
  }
  // 32 bits: a 64-bit division would link libgcc's __udivmoddi4 (see format_g17.hpp).
  void put_uint(std::uint32_t v) {
    char t[12];
    int n = 0;
    do {
      t[n++] = static_cast<char>('0' + v % 10);
      v /= 10;
    } while (v != 0);
    while (n > 0) put(t[--n]);
  }
  void put_int(std::int32_t v) {
    if (v < 0) {
      put('-');
      put_uint(static_cast<std::uint32_t>(-(v + 1)) + 1u);
    } else {
      put_uint(static_cast<std::uint32_t>(v));
    }
  }
  void put_double(double v);  // %.17g
  void flush() {
    buf_[len_] = '\0';
    if (len_ > 0) semihost_write0(buf_);
    len_ = 0;
  }

 private:
  // Two CSV lines (about 65 characters each) per trap: each byte here counts against the loop
  // image's RAM budget (512 B until issue 18's footstep queue needed the room).
  static constexpr int kSize = 128;
  char buf_[kSize] = {};  // initialised: a constant-initialised global, no static constructor
  int len_ = 0;
};

}  // namespace cmpc::bm
