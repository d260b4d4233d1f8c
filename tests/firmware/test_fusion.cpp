// Accelerometer fusion: the median of fresh, in-range, consistent sources; every exclusion
// counted by its reason; the number used reported.
#include <cmath>
#include <limits>

#include "cmpc_fw/fusion.hpp"

#include <CppUTest/TestHarness.h>

namespace {
cmpc::fw::AccelSample good(double v) {
  cmpc::fw::AccelSample s;
  s.value = v;
  s.present = true;
  s.fresh = true;
  return s;
}
}  // namespace

TEST_GROUP(Fusion){};

TEST(Fusion, MedianOfAgreeingSources) {
  cmpc::fw::FusionSettings st;
  cmpc::fw::FusionCounters c;
  cmpc::fw::AccelSample s[4] = {good(0.10), good(0.12), good(0.11), good(0.13)};
  cmpc::fw::FusionResult r = cmpc::fw::fuse(s, 4, st, c);
  LONGS_EQUAL(4, r.used);
  DOUBLES_EQUAL(0.115, r.value, 1e-15);
  r = cmpc::fw::fuse(s, 3, st, c);
  LONGS_EQUAL(3, r.used);
  DOUBLES_EQUAL(0.11, r.value, 1e-15);
  r = cmpc::fw::fuse(s, 1, st, c);
  LONGS_EQUAL(1, r.used);
  DOUBLES_EQUAL(0.10, r.value, 0.0);
  CHECK_EQUAL(8u, c.used);
}

TEST(Fusion, OutlierBeyondTheBandIsExcluded) {
  cmpc::fw::FusionSettings st;
  st.band = 0.05;
  cmpc::fw::FusionCounters c;
  cmpc::fw::AccelSample s[4] = {good(0.10), good(0.90), good(0.11), good(0.12)};
  const cmpc::fw::FusionResult r = cmpc::fw::fuse(s, 4, st, c);
  LONGS_EQUAL(3, r.used);
  LONGS_EQUAL(1, r.excluded);
  DOUBLES_EQUAL(0.11, r.value, 1e-15);
  CHECK_EQUAL(1u, c.excluded_band);
}

TEST(Fusion, StaleE2eAndRangeAreExcludedByReason) {
  cmpc::fw::FusionSettings st;
  st.limit = 10.0;
  cmpc::fw::FusionCounters c;
  cmpc::fw::AccelSample s[4] = {good(0.2), good(0.2), good(50.0), good(0.21)};
  s[0].fresh = false;
  s[1].e2e_failed = true;
  const cmpc::fw::FusionResult r = cmpc::fw::fuse(s, 4, st, c);
  LONGS_EQUAL(1, r.used);
  LONGS_EQUAL(3, r.excluded);
  DOUBLES_EQUAL(0.21, r.value, 0.0);
  CHECK_EQUAL(1u, c.excluded_stale);
  CHECK_EQUAL(1u, c.excluded_e2e);
  CHECK_EQUAL(1u, c.excluded_range);
}

TEST(Fusion, NanIsOutOfRange) {
  cmpc::fw::FusionSettings st;
  cmpc::fw::FusionCounters c;
  cmpc::fw::AccelSample s[2] = {good(std::numeric_limits<double>::quiet_NaN()), good(0.3)};
  const cmpc::fw::FusionResult r = cmpc::fw::fuse(s, 2, st, c);
  LONGS_EQUAL(1, r.used);
  DOUBLES_EQUAL(0.3, r.value, 0.0);
  CHECK_EQUAL(1u, c.excluded_range);
}

TEST(Fusion, NoUsableSourceIsReported) {
  cmpc::fw::FusionSettings st;
  cmpc::fw::FusionCounters c;
  cmpc::fw::AccelSample s[2] = {good(0.1), good(0.1)};
  s[0].fresh = false;
  s[1].fresh = false;
  const cmpc::fw::FusionResult r = cmpc::fw::fuse(s, 2, st, c);
  CHECK_FALSE(r.ok());
  LONGS_EQUAL(0, r.used);
  CHECK_EQUAL(1u, c.no_source_ticks);
  CHECK_EQUAL(2u, c.excluded_stale);
}

TEST(Fusion, TwoDisagreeingSourcesAreBothLeftOut) {
  // With two sources that disagree, neither can be trusted over the other.
  cmpc::fw::FusionSettings st;
  cmpc::fw::FusionCounters c;
  cmpc::fw::AccelSample s[2] = {good(0.1), good(0.5)};
  const cmpc::fw::FusionResult r = cmpc::fw::fuse(s, 2, st, c);
  CHECK_FALSE(r.ok());
  CHECK_EQUAL(2u, c.excluded_band);
}
