// Fusion of up to four surface accelerometers, one axis at a time: the median of the sources that
// are fresh, in range and consistent. A source is excluded (and counted, by reason) when it is
// stale, its last frame failed the E2E checks, its value is out of range, or it lies farther than
// `band` from the median of the candidates. No heap, no OS, O(sources^2).
#pragma once
#include <cstddef>
#include <cstdint>

namespace cmpc::fw {

constexpr std::size_t kMaxAccelSources = 4;

struct AccelSample {
  double value = 0.0;
  bool present = false;  // a configured source (the loop passes every configured one; one that
                         // never spoke is present and not fresh: excluded as stale)
  bool fresh = false;    // received within the freshness window
  bool e2e_failed = false;  // its latest frame failed CRC / counter checks
};

struct FusionCounters {
  std::uint64_t used = 0;           // source-ticks that entered the median
  std::uint64_t excluded_stale = 0;
  std::uint64_t excluded_e2e = 0;
  std::uint64_t excluded_range = 0;
  std::uint64_t excluded_band = 0;  // inconsistent with the others
  std::uint64_t no_source_ticks = 0;
};

struct FusionResult {
  double value = 0.0;
  std::uint8_t used = 0;      // sources in the median
  std::uint8_t excluded = 0;  // present sources left out this tick
  bool ok() const { return used > 0; }
};

struct FusionSettings {
  double band = 0.05;    // m/s^2: farther than this from the others' median is an outlier
  double limit = 50.0;   // m/s^2: |a| above it is out of range
};

// Median of `n` values (n <= kMaxAccelSources), by insertion sort of a local copy.
double median_of(const double* v, std::size_t n);

FusionResult fuse(const AccelSample* samples, std::size_t count, const FusionSettings& s, FusionCounters& c);

}  // namespace cmpc::fw
