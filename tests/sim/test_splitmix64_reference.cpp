// splitmix64 must reproduce the reference generator bit for bit: the random scenario is defined by
// its outputs. Seeds 0 and 1234567 are published reference streams; seed 1 (the scenario's default)
// was computed with an independent arbitrary-precision implementation.
#include <cstdint>

#include "cmpc_sim/splitmix64.hpp"

#include "sim_test_support.hpp"  // last: CppUTest redefines new

using cmpc::sim::SplitMix64;

TEST_GROUP(SplitMix64Reference){};

TEST(SplitMix64Reference, SeedZeroFirstOutputsAreTheKnownOnes) {
  SplitMix64 g(0);
  CHECK_EQUAL(0xe220a8397b1dcdafULL, g.next());
  CHECK_EQUAL(0x6e789e6aa1b965f4ULL, g.next());
  CHECK_EQUAL(0x06c45d188009454fULL, g.next());
}

TEST(SplitMix64Reference, Seed1234567MatchesThePublishedDecimalStream) {
  SplitMix64 g(1234567);
  const std::uint64_t expected[] = {6457827717110365317ULL, 3203168211198807973ULL, 9817491932198370423ULL,
                                    4593380528125082431ULL, 16408922859458223821ULL};
  for (std::uint64_t e : expected) CHECK_EQUAL(e, g.next());
}

TEST(SplitMix64Reference, SeedOneIsTheIndependentlyComputedStream) {
  SplitMix64 g(1);
  CHECK_EQUAL(0x910a2dec89025cc1ULL, g.next());
  CHECK_EQUAL(0xbeeb8da1658eec67ULL, g.next());
  CHECK_EQUAL(0xf893a2eefb32555eULL, g.next());
}

TEST(SplitMix64Reference, UniformIsTheTop53BitsTimesTwoToTheMinus53) {
  SplitMix64 g(1), h(1);
  for (int i = 0; i < 100; ++i) {
    const std::uint64_t raw = h.next();
    const double u = g.uniform();
    DOUBLES_EQUAL(static_cast<double>(raw >> 11) / 9007199254740992.0, u, 0.0);
    CHECK(u >= 0.0 && u < 1.0);
  }
  SplitMix64 s(1);
  DOUBLES_EQUAL(0.5665615751722809, s.uniform(), 1e-16);
}
