// A classic CAN frame (ISO 11898-1, up to 8 data bytes) as every backend and the protocol see it.
// Plain data, no OS types: the SocketCAN backend converts to `struct can_frame` at its edge.
#pragma once
#include <cstdint>

namespace cmpc::hal {

struct CanFrame {
  static constexpr std::uint32_t kStandardIdMask = 0x7FFu;       // 11-bit identifier
  static constexpr std::uint32_t kExtendedIdMask = 0x1FFFFFFFu;  // 29-bit identifier
  static constexpr std::uint8_t kMaxDlc = 8;

  enum Flags : std::uint8_t {
    kExtended = 1u << 0,  // 29-bit identifier
    kRemote = 1u << 1,    // remote transmission request (no data)
    kError = 1u << 2,     // an error frame reported by the controller (never sent)
  };

  std::uint32_t id = 0;    // 11 or 29 bits, by kExtended
  std::uint8_t dlc = 0;    // 0..8
  std::uint8_t flags = 0;  // Flags
  std::uint8_t data[8] = {0, 0, 0, 0, 0, 0, 0, 0};

  bool extended() const { return (flags & kExtended) != 0; }
  bool remote() const { return (flags & kRemote) != 0; }
  bool error() const { return (flags & kError) != 0; }

  // Identifier within its width and DLC within 0..8: what a backend checks before sending.
  bool well_formed() const {
    const std::uint32_t mask = extended() ? kExtendedIdMask : kStandardIdMask;
    return (id & ~mask) == 0 && dlc <= kMaxDlc;
  }
};

// A received frame with the time it arrived, on the receiving backend's monotonic clock.
struct TimestampedFrame {
  CanFrame frame{};
  std::int64_t rx_time_ns = 0;
};

}  // namespace cmpc::hal
