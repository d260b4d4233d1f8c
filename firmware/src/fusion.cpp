#include "cmpc_fw/fusion.hpp"

namespace cmpc::fw {

namespace {
double abs_of(double x) { return x < 0.0 ? -x : x; }
}  // namespace

double median_of(const double* v, std::size_t n) {
  double a[kMaxAccelSources] = {0.0, 0.0, 0.0, 0.0};
  if (n == 0) return 0.0;
  if (n > kMaxAccelSources) n = kMaxAccelSources;
  for (std::size_t i = 0; i < n; ++i) {
    std::size_t j = i;
    while (j > 0 && a[j - 1] > v[i]) {
      a[j] = a[j - 1];
      --j;
    }
    a[j] = v[i];
  }
  return n % 2 == 1 ? a[n / 2] : 0.5 * (a[n / 2 - 1] + a[n / 2]);
}

FusionResult fuse(const AccelSample* samples, std::size_t count, const FusionSettings& s, FusionCounters& c) {
  if (count > kMaxAccelSources) count = kMaxAccelSources;
  FusionResult r;
  double cand[kMaxAccelSources] = {0.0, 0.0, 0.0, 0.0};
  std::size_t n = 0;
  for (std::size_t i = 0; i < count; ++i) {
    const AccelSample& a = samples[i];
    if (!a.present) continue;
    // NaN fails the range test too (comparisons with NaN are false).
    if (a.e2e_failed) {
      ++c.excluded_e2e;
    } else if (!a.fresh) {
      ++c.excluded_stale;
    } else if (!(abs_of(a.value) <= s.limit)) {
      ++c.excluded_range;
    } else {
      cand[n] = a.value;
      ++n;
      continue;
    }
    ++r.excluded;
  }
  // Consistency: a candidate farther than the band from the candidates' median is an outlier.
  // A single outlier cannot move the median of three or more far; with two sources that disagree
  // the median is their mean and neither can be told right, so both are left out.
  double kept[kMaxAccelSources] = {0.0, 0.0, 0.0, 0.0};
  std::size_t m = 0;
  const double centre = median_of(cand, n);
  for (std::size_t i = 0; i < n; ++i) {
    if (abs_of(cand[i] - centre) <= s.band) {
      kept[m++] = cand[i];
    } else {
      ++c.excluded_band;
      ++r.excluded;
    }
  }
  if (m == 0) {
    ++c.no_source_ticks;
    return r;
  }
  r.value = median_of(kept, m);
  r.used = static_cast<std::uint8_t>(m);
  c.used += m;
  return r;
}

}  // namespace cmpc::fw
