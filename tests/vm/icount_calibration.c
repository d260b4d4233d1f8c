/* Calibration of the arm64 board's instruction clock (cross_check.sh; in the VM under QEMU's
 * -icount shift=0, where 1 ns of the guest's time is one instruction): a loop of exactly
 * 2 x 2,000,000 instructions (subs, b.ne) timed on the thread's CPU clock, the clock cmpc-sil's
 * tick compute figures use. Prints one line: "icount-calibration: N instructions, T ns". */
#include <stdio.h>
#include <time.h>

static long long thread_ns(void) {
  struct timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return (long long)t.tv_sec * 1000000000LL + t.tv_nsec;
}

int main(void) {
  const long iterations = 2000000;
  const long long t0 = thread_ns();
  __asm__ volatile("mov x9, %0\n1:\n subs x9, x9, #1\n b.ne 1b\n" : : "r"(iterations) : "x9", "cc");
  const long long t1 = thread_ns();
  printf("icount-calibration: %ld instructions, %lld ns\n", 2 * iterations, t1 - t0);
  return 0;
}
