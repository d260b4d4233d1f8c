// One CAN bus as the controller uses it: non-blocking send and receive, receive filters and
// monotonic counters. Backends (SocketCAN, the in-memory bus, a board's peripheral) implement it;
// nothing here names an OS or a register. No call blocks, allocates or throws.
#pragma once
#include <cstddef>
#include <cstdint>

#include "cmpc_hal/can_frame.hpp"

namespace cmpc::hal {

enum class SendResult : std::uint8_t {
  Sent = 0,       // handed to the controller / kernel queue
  QueueFull = 1,  // no room now (SocketCAN ENOBUFS/EAGAIN, peripheral mailboxes busy): retry later
  Error = 2,      // frame malformed, bus off or interface down: counted in tx_rejected
};

enum class ReceiveResult : std::uint8_t {
  Frame = 0,  // `out` holds a frame
  Empty = 1,  // nothing pending
  Error = 2,  // the backend failed to read (interface down, ...): counted in rx_errors
};

// The controller's fault confinement (ISO 11898-1) as the backend last saw it. The values are
// stable (they go on the wire and into logs); Warning came later, hence its number.
enum class BusState : std::uint8_t {
  Active = 0,   // error-active, both error counters below 96: normal operation
  Passive = 1,  // error-passive: an error counter at 128 or more; still sending, but an error
                // flag it raises no longer destroys others' frames, and it waits 8 bits more
  BusOff = 2,   // the transmit error counter passed 255: the controller left the bus;
                // recover() tries to rejoin
  Down = 3,     // interface not up / not opened
  Warning = 4,  // still error-active, but an error counter reached 96: errors are accumulating
};

constexpr const char* to_string(BusState s) {
  switch (s) {
    case BusState::Active: return "active";
    case BusState::Warning: return "warning";
    case BusState::Passive: return "passive";
    case BusState::BusOff: return "bus_off";
    case BusState::Down: return "down";
  }
  return "unknown";
}

// True while the controller takes part in bus traffic (it can send and receive).
constexpr bool on_bus(BusState s) {
  return s == BusState::Active || s == BusState::Warning || s == BusState::Passive;
}

// A frame passes a filter when (frame.id & mask) == (id & mask) and its width matches `extended`.
struct CanFilter {
  std::uint32_t id = 0;
  std::uint32_t mask = 0;
  bool extended = false;
};

// Monotonic counters (never decremented) and, last, the controller's two error counters as it
// last reported them (levels that rise and fall, 0 when the backend cannot read them).
struct CanBusStats {
  std::uint64_t frames_in = 0;         // data/remote frames delivered by receive()
  std::uint64_t frames_out = 0;        // frames accepted by send() (SendResult::Sent)
  std::uint64_t tx_rejected = 0;       // send() returned QueueFull or Error
  std::uint64_t rx_overflows = 0;      // frames the backend lost before receive() saw them
  std::uint64_t rx_errors = 0;         // receive() returned Error
  std::uint64_t error_frames = 0;      // error frames reported by the controller
  std::uint64_t bus_off_events = 0;    // transitions into BusState::BusOff
  std::uint64_t recoveries = 0;        // successful recover() calls
  std::uint64_t warning_events = 0;    // transitions into BusState::Warning
  std::uint64_t passive_events = 0;    // transitions into BusState::Passive
  std::uint16_t tx_error_counter = 0;  // the controller's TEC (0..255; bus-off beyond)
  std::uint16_t rx_error_counter = 0;  // the controller's REC
};

class CanBus {
 public:
  static constexpr std::size_t kMaxFilters = 8;

  virtual ~CanBus() = default;

  // Non-blocking. A malformed frame (see CanFrame::well_formed) is SendResult::Error.
  [[nodiscard]] virtual SendResult send(const CanFrame& frame) = 0;

  // Non-blocking: one pending frame, oldest first. Error frames are consumed by the backend
  // (counted, BusState updated) and never returned here.
  [[nodiscard]] virtual ReceiveResult receive(TimestampedFrame& out) = 0;

  // Replaces the receive filters; count 0 accepts every frame. Returns false when count exceeds
  // kMaxFilters or the backend refused them (the previous filters stay).
  [[nodiscard]] virtual bool set_filters(const CanFilter* filters, std::size_t count) = 0;

  virtual BusState state() const = 0;

  // Tries to bring a bus-off or down interface back; true when the bus is usable again.
  [[nodiscard]] virtual bool recover() = 0;

  virtual const CanBusStats& stats() const = 0;
};

}  // namespace cmpc::hal
