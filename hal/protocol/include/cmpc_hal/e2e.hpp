// End-to-end protection of every protocol frame. What it is, named for what it is: CRC-8/SAE-J1850
// over the identifier and the payload with a 4-bit alive counter, modelled on AUTOSAR E2E
// profile 1 (its layout: CRC in byte 0, counter in the low nibble of byte 1, the identifier's two
// bytes as the data ID, low byte first). It is not profile 1 itself: the counter runs 0..15 (profile
// 1: 0..14), the CRC is the plain CRC-8/SAE-J1850 (start 0xFF, final xor 0xFF; check value of
// "123456789" 0x4B, tests/hal/test_crc8_check_values.cpp), and the data ID is the CAN identifier
// (it changes with the base identifier).
//   byte 0        CRC-8/SAE-J1850 (poly 0x1D, init 0xFF, final xor 0xFF) over the 11-bit CAN
//                 identifier (low byte, then high byte) and bytes 1..7;
//   byte 1 [3:0]  a 4-bit alive counter, +1 per frame sent, modulo 16.
// A receiver keeps one E2eMonitor per message and classifies every frame whose identifier it
// knows as ok, corrupted, repeated, skipped or wrong sequence, and the message as stale after its
// timeout. A sender that restarts (its counter starts again anywhere) is followed again after two
// consecutive frames of its new sequence, or at once after the message's counter timeout without
// a good frame (libcanard's transfer-ID timeout; AUTOSAR's resynchronisation after WRONGSEQUENCE).
// Fixed size, no heap, no exceptions, no OS: the firmware and the bare-metal image use it.
#pragma once
#include <cstddef>
#include <cstdint>

namespace cmpc::proto {

// CRC-8 SAE J1850 of `size` bytes, continuing from `crc` (pass kCrc8Init for a fresh start) and
// without the final xor; crc8_j1850() below applies it. Bitwise: 8 shifts per byte, no table.
constexpr std::uint8_t kCrc8Init = 0xFF;
constexpr std::uint8_t kCrc8XorOut = 0xFF;
constexpr std::uint8_t crc8_j1850_update(std::uint8_t crc, const std::uint8_t* data, std::size_t size) {
  for (std::size_t i = 0; i < size; ++i) {
    crc = static_cast<std::uint8_t>(crc ^ data[i]);
    for (int bit = 0; bit < 8; ++bit) {
      crc = (crc & 0x80u) != 0 ? static_cast<std::uint8_t>((crc << 1) ^ 0x1Du) : static_cast<std::uint8_t>(crc << 1);
    }
  }
  return crc;
}

// The published CRC-8/SAE-J1850: check value of "123456789" is 0x4B.
constexpr std::uint8_t crc8_j1850(const std::uint8_t* data, std::size_t size) {
  return static_cast<std::uint8_t>(crc8_j1850_update(kCrc8Init, data, size) ^ kCrc8XorOut);
}

// The E2E CRC of an 8-byte frame with identifier `can_id` (byte 0 of `data` is not read).
constexpr std::uint8_t e2e_crc(std::uint32_t can_id, const std::uint8_t (&data)[8]) {
  const std::uint8_t id_bytes[2] = {static_cast<std::uint8_t>(can_id & 0xFFu),
                                    static_cast<std::uint8_t>((can_id >> 8) & 0xFFu)};
  std::uint8_t crc = crc8_j1850_update(kCrc8Init, id_bytes, 2);
  crc = crc8_j1850_update(crc, data + 1, 7);
  return static_cast<std::uint8_t>(crc ^ kCrc8XorOut);
}

constexpr std::uint8_t kCounterModulo = 16;
// A jump of up to this many counts is frames lost (skipped); a larger one is a wrong sequence (a
// restarted sender or a late, reordered frame). Timeouts are a few periods, so a longer loss is
// caught as stale first.
constexpr std::uint8_t kMaxCounterJump = 7;

constexpr std::uint8_t next_counter(std::uint8_t counter) {
  return static_cast<std::uint8_t>((counter + 1u) % kCounterModulo);
}

// How a receiver classifies one frame of a known message.
enum class RxClass : std::uint8_t {
  Ok = 0,         // CRC good, counter one ahead of the last accepted (or the first after a resync)
  Corrupted = 1,  // CRC mismatch: nothing in the frame is trusted, not even its counter
  Repeated = 2,   // counter equal to or behind the last accepted: old data, not passed on
  Skipped = 3,    // CRC good, counter jumped: frames were lost (`lost` says how many); data is new
  WrongSequence = 4,  // CRC good, counter more than kMaxCounterJump ahead: not passed on; two
                      // in a row of a new sequence resynchronise (a restarted sender)
  Rejected = 5,   // CRC good but the values refused (range, reserved bits): the monitor is untouched
};

constexpr const char* to_string(RxClass c) {
  switch (c) {
    case RxClass::Ok: return "ok";
    case RxClass::Corrupted: return "corrupted";
    case RxClass::Repeated: return "repeated";
    case RxClass::Skipped: return "skipped";
    case RxClass::WrongSequence: return "wrong_sequence";
    case RxClass::Rejected: return "rejected";
  }
  return "unknown";
}

// Monotonic counters of one message's receiver.
struct E2eCounters {
  std::uint64_t ok = 0;
  std::uint64_t corrupted = 0;
  std::uint64_t repeated = 0;
  std::uint64_t skipped = 0;       // frames classified Skipped
  std::uint64_t lost = 0;          // frames lost, summed over the skips
  std::uint64_t stale_events = 0;  // transitions into stale
  std::uint64_t resyncs = 0;       // first frames after start, stale, a counter timeout or a new
                                   // sequence (counted in ok too)
  std::uint64_t rejected = 0;      // CRC-good frames whose values the decoder refused
  std::uint64_t wrong_sequence = 0;  // frames classified WrongSequence
};

// One message's E2E state and staleness. timeout_ns <= 0: never stale (a sporadic message).
// counter_timeout_ns > 0: after that long without a good frame any counter is accepted again
// (a sporadic sender that restarted); <= 0: only staleness resynchronises.
class E2eMonitor {
 public:
  constexpr E2eMonitor() = default;
  constexpr E2eMonitor(std::int64_t timeout_ns, std::int64_t counter_timeout_ns)
      : timeout_ns_(timeout_ns), counter_timeout_ns_(counter_timeout_ns) {}

  // Starts waiting at `now_ns`: the message is stale when nothing good arrives within the timeout.
  constexpr void reset(std::int64_t now_ns) {
    synced_ = false;
    stale_ = false;
    candidate_valid_ = false;
    last_good_ns_ = now_ns;
  }

  // A frame whose CRC failed: counted, nothing else moves (its counter is not trusted).
  constexpr RxClass on_corrupted(std::int64_t rx_time_ns) {
    poll(rx_time_ns);
    ++counters_.corrupted;
    return RxClass::Corrupted;
  }

  // Classifies one CRC-good frame, received at `rx_time_ns`, whose values the decoder accepted.
  // `lost` gets the frames lost (Skipped), else 0. Checks staleness at rx_time_ns first, so a frame
  // after a long gap counts a stale event.
  constexpr RxClass on_frame(std::uint8_t counter, std::int64_t rx_time_ns, std::uint8_t& lost) {
    lost = 0;
    poll(rx_time_ns);
    counter = static_cast<std::uint8_t>(counter % kCounterModulo);
    if (!synced_ || stale_ || counter_timed_out(rx_time_ns)) return resync(counter, rx_time_ns);
    const auto delta = static_cast<std::uint8_t>((counter + kCounterModulo - last_counter_) % kCounterModulo);
    if (delta == 0) {
      ++counters_.repeated;
      return RxClass::Repeated;
    }
    if (delta > kMaxCounterJump) {
      // The frame after a wrong-sequence one continues its sequence: the sender restarted.
      if (candidate_valid_ && counter == next_counter(candidate_)) return resync(counter, rx_time_ns);
      candidate_ = counter;
      candidate_valid_ = true;
      ++counters_.wrong_sequence;
      return RxClass::WrongSequence;
    }
    candidate_valid_ = false;
    last_counter_ = counter;
    last_good_ns_ = rx_time_ns;
    if (delta == 1) {
      ++counters_.ok;
      return RxClass::Ok;
    }
    lost = static_cast<std::uint8_t>(delta - 1);
    ++counters_.skipped;
    counters_.lost += lost;
    return RxClass::Skipped;
  }

  // Updates staleness at `now_ns`; true while stale. Counts each transition into stale once.
  constexpr bool poll(std::int64_t now_ns) {
    // Unsigned difference: no overflow whatever times a backend reports.
    if (timeout_ns_ > 0 && !stale_ && now_ns > last_good_ns_ &&
        static_cast<std::uint64_t>(now_ns) - static_cast<std::uint64_t>(last_good_ns_) >
            static_cast<std::uint64_t>(timeout_ns_)) {
      stale_ = true;
      ++counters_.stale_events;
    }
    return stale_;
  }

  // The decoder refused the values of a CRC-good frame (out of range, reserved bits, not finite):
  // counted, nothing else moves (neither the counter nor the freshness).
  constexpr void note_rejected() { ++counters_.rejected; }

  constexpr bool stale() const { return stale_; }
  constexpr bool synced() const { return synced_; }
  constexpr std::int64_t last_good_ns() const { return last_good_ns_; }
  constexpr std::int64_t timeout_ns() const { return timeout_ns_; }
  constexpr std::int64_t counter_timeout_ns() const { return counter_timeout_ns_; }
  constexpr const E2eCounters& counters() const { return counters_; }

 private:
  constexpr bool counter_timed_out(std::int64_t now_ns) const {
    return counter_timeout_ns_ > 0 && now_ns > last_good_ns_ &&
           static_cast<std::uint64_t>(now_ns) - static_cast<std::uint64_t>(last_good_ns_) >
               static_cast<std::uint64_t>(counter_timeout_ns_);
  }
  constexpr RxClass resync(std::uint8_t counter, std::int64_t rx_time_ns) {
    synced_ = true;
    stale_ = false;
    candidate_valid_ = false;
    last_counter_ = counter;
    last_good_ns_ = rx_time_ns;
    ++counters_.resyncs;
    ++counters_.ok;
    return RxClass::Ok;
  }

  std::int64_t timeout_ns_ = 0;
  std::int64_t counter_timeout_ns_ = 0;
  std::int64_t last_good_ns_ = 0;
  E2eCounters counters_{};
  std::uint8_t last_counter_ = 0;
  std::uint8_t candidate_ = 0;  // the counter of the last wrong-sequence frame
  bool candidate_valid_ = false;
  bool synced_ = false;
  bool stale_ = false;
};

}  // namespace cmpc::proto
