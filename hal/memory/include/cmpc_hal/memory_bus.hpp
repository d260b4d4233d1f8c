// An in-memory CAN bus: several nodes (each a CanBus) on one medium, timestamps from an injected
// clock, and seeded fault injection. Deterministic: the same seed, clock steps and send order give
// the same deliveries, faults and counters.
//
// Faults (at most one per frame; each is appended to the fault log with the frame, node and time,
// so a test can check that every one was detected):
//   Drop       the frame never reaches the other nodes
//   Delay      the sender's transmission stalls for `param` ns; its later frames queue behind it
//   Corrupt    one data byte is xored with a non-zero mask (param = byte | mask << 8)
//   Reorder    the frame is held until the sender's next frame with the same identifier has gone
//   Duplicate  the frame is delivered twice
//   SenderStopped  the node's frames are silently swallowed for `param` ns (send still says Sent)
//   BusOff     the node goes bus-off for at least `param` ns: send() fails until recover() succeeds
// Random faults come from FaultConfig (rates in parts per million per frame, drawn with a
// splitmix64 stream of the seed); scripted ones from inject_next(), stop_sender(), force_bus_off().
//
// Memory: fixed capacity (std::array), nothing allocated after construction; sizeof(MemoryBus) is
// the whole budget. Single-threaded.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>

#include "cmpc_hal/can_bus.hpp"
#include "cmpc_hal/clock.hpp"

namespace cmpc::hal {

// splitmix64 (Steele, Lea, Flood 2014): the fault stream's generator, kept here so hal needs
// nothing from tools/.
class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  // Uniform in [0, bound) for bound > 0 (modulo bias below 2^-40 for the bounds used here).
  std::uint64_t below(std::uint64_t bound) { return bound == 0 ? 0 : next() % bound; }

 private:
  std::uint64_t state_;
};

enum class FaultKind : std::uint8_t { Drop, Delay, Corrupt, Reorder, Duplicate, SenderStopped, BusOff };
constexpr std::size_t kFaultKindCount = 7;

constexpr const char* to_string(FaultKind k) {
  switch (k) {
    case FaultKind::Drop: return "drop";
    case FaultKind::Delay: return "delay";
    case FaultKind::Corrupt: return "corrupt";
    case FaultKind::Reorder: return "reorder";
    case FaultKind::Duplicate: return "duplicate";
    case FaultKind::SenderStopped: return "sender_stopped";
    case FaultKind::BusOff: return "bus_off";
  }
  return "unknown";
}

struct FaultEvent {
  FaultKind kind = FaultKind::Drop;
  std::uint8_t node = 0;   // the sender
  CanFrame frame{};        // the frame as sent, before any corruption
  std::int64_t time_ns = 0;
  std::int64_t param = 0;  // see the table above
};

struct FaultConfig {
  std::uint64_t seed = 1;
  // Per-frame rates in parts per million; their sum must not exceed 1000000.
  std::array<std::uint32_t, kFaultKindCount> rate_ppm{};  // indexed by FaultKind
  std::int64_t delay_min_ns = 0;
  std::int64_t delay_max_ns = 0;
  std::int64_t stop_ns = 0;     // how long a stopped sender stays silent
  std::int64_t bus_off_ns = 0;  // how long a bus-off node cannot recover
  // Only frames passing this filter are faulted (mask 0: every frame).
  CanFilter target{};
  // At least this many eligible frames pass clean before the first and after each random fault:
  // isolated faults let a test attribute every detection to one injection.
  std::uint32_t min_gap_frames = 0;

  std::uint32_t& rate(FaultKind k) { return rate_ppm[static_cast<std::size_t>(k)]; }
};

class MemoryBus;

// One node on the bus. It does not receive its own frames.
class MemoryBusNode final : public CanBus {
 public:
  static constexpr std::size_t kRxCapacity = 64;

  SendResult send(const CanFrame& frame) override;
  ReceiveResult receive(TimestampedFrame& out) override;
  bool set_filters(const CanFilter* filters, std::size_t count) override;
  BusState state() const override { return state_; }
  bool recover() override;
  const CanBusStats& stats() const override { return stats_; }

 private:
  friend class MemoryBus;
  bool accepts(const CanFrame& frame) const;
  void push(const CanFrame& frame, std::int64_t rx_time_ns);

  MemoryBus* bus_ = nullptr;
  std::uint8_t index_ = 0;
  BusState state_ = BusState::Down;
  CanBusStats stats_{};
  std::array<CanFilter, kMaxFilters> filters_{};
  std::size_t filter_count_ = 0;
  std::array<TimestampedFrame, kRxCapacity> rx_{};
  std::size_t rx_head_ = 0;
  std::size_t rx_size_ = 0;
  std::int64_t stopped_until_ns_ = 0;
  std::int64_t bus_off_until_ns_ = 0;
  bool scripted_pending_ = false;
  FaultKind scripted_kind_ = FaultKind::Drop;
  std::int64_t scripted_param_ = 0;
};

struct MemoryBusStats {
  std::uint64_t frames_sent = 0;       // accepted by a node's send()
  std::uint64_t deliveries = 0;        // frame copies put into receive queues
  std::uint64_t swallowed = 0;         // frames of stopped senders
  std::uint64_t faults_suppressed = 0; // random faults not injected because the log was full
  std::array<std::uint64_t, kFaultKindCount> faults{};  // injected, by kind
};

class MemoryBus {
 public:
  static constexpr std::size_t kMaxNodes = 8;
  static constexpr std::size_t kPendingCapacity = 64;
  static constexpr std::size_t kFaultLogCapacity = 512;

  // `node_count` nodes (at most kMaxNodes), all active. The clock must outlive the bus.
  MemoryBus(const MonotonicClock& clock, std::size_t node_count, const FaultConfig& faults = {});
  MemoryBus(const MemoryBus&) = delete;
  MemoryBus& operator=(const MemoryBus&) = delete;

  std::size_t node_count() const { return node_count_; }
  MemoryBusNode& node(std::size_t i) { return nodes_[i < node_count_ ? i : 0]; }

  // Scripted faults. inject_next applies `kind` to the node's next frame (param as in the table;
  // for SenderStopped and BusOff the duration). False for a bad node index.
  bool inject_next(std::size_t node, FaultKind kind, std::int64_t param = 0);
  bool stop_sender(std::size_t node, std::int64_t duration_ns);
  bool force_bus_off(std::size_t node, std::int64_t duration_ns);

  // Delivers every delayed frame due by now (receive() does this itself) and, with
  // release_held, also the frames reorder is holding back.
  void flush(bool release_held);

  const FaultEvent* fault_log() const { return log_.data(); }
  std::size_t fault_count() const { return log_size_; }
  void clear_fault_log() { log_size_ = 0; }
  // Suspends (true) or resumes random faults; scripted ones still apply.
  void pause_faults(bool paused) { paused_ = paused; }
  const MemoryBusStats& stats() const { return stats_; }
  std::size_t pending() const;

 private:
  friend class MemoryBusNode;

  struct Pending {
    CanFrame frame{};
    std::int64_t release_ns = 0;
    std::uint64_t sequence = 0;  // ties broken in send order
    std::uint8_t sender = 0;
    bool used = false;
    bool held = false;  // reorder: waits for the sender's next frame with this identifier
  };

  SendResult transmit(MemoryBusNode& sender, const CanFrame& frame);
  bool record(FaultKind kind, std::uint8_t node, const CanFrame& frame, std::int64_t param);
  bool choose_fault(const MemoryBusNode& sender, const CanFrame& frame, FaultKind& kind, std::int64_t& param);
  void deliver(std::uint8_t sender, const CanFrame& frame, std::int64_t time_ns);
  bool enqueue(std::uint8_t sender, const CanFrame& frame, std::int64_t release_ns, bool held);
  void release_held_after(std::uint8_t sender, std::uint32_t id, bool extended);
  std::int64_t sender_backlog_until(std::uint8_t sender) const;
  void deliver_due(std::int64_t now_ns);
  static bool passes(const CanFilter& f, const CanFrame& frame);

  const MonotonicClock& clock_;
  std::size_t node_count_;
  FaultConfig faults_;
  SplitMix64 rng_;
  std::array<MemoryBusNode, kMaxNodes> nodes_{};
  std::array<Pending, kPendingCapacity> pending_{};
  std::uint64_t sequence_ = 0;
  std::array<FaultEvent, kFaultLogCapacity> log_{};
  std::size_t log_size_ = 0;
  MemoryBusStats stats_{};
  std::uint64_t clean_since_fault_ = 0;  // the gap applies before the first fault too
  bool paused_ = false;
};

}  // namespace cmpc::hal
