// Tick compute times in a fixed histogram (1 us bins up to 20 ms, one overflow bin): median, p99
// and max at any time without storing samples or allocating.
#pragma once
#include <cstddef>
#include <cstdint>

namespace cmpc::fw {

class ComputeStats {
 public:
  static constexpr std::size_t kBins = 20000;  // 1 us each

  void add(std::int64_t ns) {
    if (ns < 0) ns = 0;
    const auto us = static_cast<std::uint64_t>(ns / 1000);
    ++bins_[us < kBins ? us : kBins];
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
    for (std::size_t i = 0; i <= kBins; ++i) {
      seen += bins_[i];
      if (seen >= target) {
        const std::int64_t edge = static_cast<std::int64_t>(i + 1) * 1000;
        return i == kBins || edge > max_ns_ ? max_ns_ : edge;
      }
    }
    return max_ns_;
  }

 private:
  std::uint32_t bins_[kBins + 1] = {};
  std::uint64_t count_ = 0;
  std::int64_t max_ns_ = 0;
};

}  // namespace cmpc::fw
