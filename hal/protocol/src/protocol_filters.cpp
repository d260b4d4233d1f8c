#include "cmpc_hal/protocol_filters.hpp"

namespace cmpc::proto {
namespace {

bool same_name(const char* a, const char* b) {
  if (a == nullptr || b == nullptr) return false;
  while (*a != '\0' && *a == *b) {
    ++a;
    ++b;
  }
  return *a == *b;
}

// One bit set: the two filters cover identifiers that differ there and only there.
bool single_bit(std::uint32_t v) { return v != 0 && (v & (v - 1)) == 0; }

}  // namespace

bool receive_filters(const ProtocolConfig& config, const char* receiver, hal::CanFilter* out, std::size_t capacity,
                     std::size_t& count) {
  count = 0;
  if (!valid(config) || out == nullptr) return false;
  // Exact filters first, one per message (the table has kMessageCount entries at most).
  hal::CanFilter work[kMessageCount];
  std::size_t n = 0;
  for (const MessageSpec& m : kMessages) {
    if (!same_name(m.receiver, receiver)) continue;
    work[n++] = hal::CanFilter{can_id(config, m.message), hal::CanFrame::kStandardIdMask, false};
  }
  if (n == 0) return false;
  // Merge pairs with the same mask whose identifiers differ in one bit of it, until none is left
  // (each merge is exactly the union of the two: the cover never admits a foreign identifier).
  for (bool merged = true; merged;) {
    merged = false;
    for (std::size_t i = 0; i < n && !merged; ++i) {
      for (std::size_t j = i + 1; j < n && !merged; ++j) {
        const std::uint32_t diff = (work[i].id ^ work[j].id) & work[i].mask;
        if (work[i].mask != work[j].mask || !single_bit(diff)) continue;
        work[i].mask &= ~diff;
        work[i].id &= work[i].mask;
        work[j] = work[--n];
        merged = true;
      }
    }
  }
  if (n > capacity) return false;
  for (std::size_t i = 0; i < n; ++i) out[i] = work[i];
  count = n;
  return true;
}

}  // namespace cmpc::proto
