// Tick compute times in a fixed histogram (Bins bins of BinNs each, one overflow bin): median,
// p99 and max at any time without storing samples or allocating. The storage is a compile-time
// choice: the host keeps 1 us bins up to 20 ms (80 KB); a target with a small RAM takes a coarse
// one (TargetComputeStats: 100 us bins, under 1 KB). add() divides in 32 bits only (the clamped
// value fits), so no 64-bit division from the runtime library is linked on a 32-bit target.
#pragma once
#include <cstddef>
#include <cstdint>

namespace cmpc::fw {

template <std::uint32_t Bins, std::uint32_t BinNs>
class ComputeStatsT {
  static_assert(Bins > 0 && BinNs > 0, "a histogram needs bins");
  static_assert(std::uint64_t{Bins} * BinNs <= 0xFFFFFFFFull, "the range must fit 32 bits");

 public:
  static constexpr std::uint32_t kBins = Bins;
  static constexpr std::uint32_t kBinNs = BinNs;
  static constexpr std::int64_t kRangeNs = std::int64_t{Bins} * BinNs;  // beyond: the overflow bin

  void add(std::int64_t ns) {
    if (ns < 0) ns = 0;
    const std::uint32_t bin = ns >= kRangeNs ? Bins : static_cast<std::uint32_t>(ns) / BinNs;
    ++bins_[bin];
    ++count_;
    if (ns > max_ns_) max_ns_ = ns;
  }
  std::uint64_t count() const { return count_; }
  std::int64_t max_ns() const { return max_ns_; }
  // Upper edge of the bin holding quantile q in [0, 1], ns (0 when empty; max for the overflow).
  std::int64_t quantile_ns(double q) const {
    if (count_ == 0) return 0;
    const auto target = static_cast<std::uint64_t>(q * static_cast<double>(count_ - 1)) + 1;
    std::uint64_t seen = 0;
    for (std::uint32_t i = 0; i <= Bins; ++i) {
      seen += bins_[i];
      if (seen >= target) {
        const std::int64_t edge = static_cast<std::int64_t>(i + 1) * BinNs;
        return i == Bins || edge > max_ns_ ? max_ns_ : edge;
      }
    }
    return max_ns_;
  }

 private:
  std::uint32_t bins_[Bins + 1] = {};
  std::uint64_t count_ = 0;
  std::int64_t max_ns_ = 0;
};

// The host's (cmpc-fw, cmpc-sil, cmpc-replay): 1 us bins up to 20 ms.
using ComputeStats = ComputeStatsT<20000, 1000>;
// A target's: 100 us bins up to 20 ms (two 100 Hz periods), 804 B.
using TargetComputeStats = ComputeStatsT<200, 100000>;

}  // namespace cmpc::fw
