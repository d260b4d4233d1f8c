// The cross trees' suites must run as target code under qemu-user: this suite fails if it was
// compiled for the host (x86-64) or its binary is not the target's architecture.
#include <cstdint>
#include <cstring>

#include <CppUTest/TestHarness.h>

TEST_GROUP(CrossTarget){};

TEST(CrossTarget, CompiledForAnArmTarget) {
#if defined(__aarch64__)
  LONGS_EQUAL(8, sizeof(void*));
#elif defined(__arm__)
  LONGS_EQUAL(4, sizeof(void*));
  // gnueabihf: floating-point arguments travel in VFP registers.
#if !defined(__ARM_PCS_VFP)
  FAIL("armhf build without the hard-float calling convention");
#endif
#else
  FAIL("a cross-tree suite was compiled for the host");
#endif
}

TEST(CrossTarget, DoubleIsIeeeBinary64) {
  // The bare-metal and Linux comparisons with the host rely on this bit pattern.
  const double x = 0.1;
  std::uint64_t bits = 0;
  std::memcpy(&bits, &x, sizeof bits);
  UNSIGNED_LONGLONGS_EQUAL(0x3FB999999999999AULL, bits);
}
