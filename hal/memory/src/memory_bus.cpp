// The in-memory bus of memory_bus.hpp. Linear scans over small fixed arrays: a few nodes and at
// most kPendingCapacity delayed frames, so every call is O(nodes + pending^2) in the worst case.
#include "cmpc_hal/memory_bus.hpp"

namespace cmpc::hal {

// ---- node ---------------------------------------------------------------------------------

SendResult MemoryBusNode::send(const CanFrame& frame) {
  const SendResult r = bus_->transmit(*this, frame);
  if (r == SendResult::Sent) {
    ++stats_.frames_out;
  } else {
    ++stats_.tx_rejected;
  }
  return r;
}

ReceiveResult MemoryBusNode::receive(TimestampedFrame& out) {
  bus_->deliver_due(bus_->clock_.now_ns());
  if (state_ == BusState::Down) {
    ++stats_.rx_errors;
    return ReceiveResult::Error;
  }
  if (rx_size_ == 0) return ReceiveResult::Empty;
  out = rx_[rx_head_];
  rx_head_ = (rx_head_ + 1) % kRxCapacity;
  --rx_size_;
  ++stats_.frames_in;
  return ReceiveResult::Frame;
}

bool MemoryBusNode::set_filters(const CanFilter* filters, std::size_t count) {
  if (count > kMaxFilters || (count > 0 && filters == nullptr)) return false;
  for (std::size_t i = 0; i < count; ++i) filters_[i] = filters[i];
  filter_count_ = count;
  return true;
}

bool MemoryBusNode::recover() {
  if (on_bus(state_)) return true;
  if (state_ == BusState::BusOff && bus_->clock_.now_ns() >= bus_off_until_ns_) {
    state_ = BusState::Active;
    ++stats_.recoveries;
    return true;
  }
  return false;
}

bool MemoryBusNode::accepts(const CanFrame& frame) const {
  if (filter_count_ == 0) return true;
  for (std::size_t i = 0; i < filter_count_; ++i) {
    if (MemoryBus::passes(filters_[i], frame)) return true;
  }
  return false;
}

void MemoryBusNode::push(const CanFrame& frame, std::int64_t rx_time_ns) {
  if (!on_bus(state_)) return;  // off the bus
  if (!accepts(frame)) return;
  if (rx_size_ == kRxCapacity) {
    ++stats_.rx_overflows;
    return;
  }
  TimestampedFrame& slot = rx_[(rx_head_ + rx_size_) % kRxCapacity];
  slot.frame = frame;
  slot.rx_time_ns = rx_time_ns;
  ++rx_size_;
}

// ---- bus ----------------------------------------------------------------------------------

MemoryBus::MemoryBus(const MonotonicClock& clock, std::size_t node_count, const FaultConfig& faults)
    : clock_(clock), node_count_(node_count > kMaxNodes ? kMaxNodes : node_count), faults_(faults), rng_(faults.seed) {
  for (std::size_t i = 0; i < node_count_; ++i) {
    nodes_[i].bus_ = this;
    nodes_[i].index_ = static_cast<std::uint8_t>(i);
    nodes_[i].state_ = BusState::Active;
  }
  // Unused slots still point at the bus, so node() never hands out a dangling node.
  for (std::size_t i = node_count_; i < kMaxNodes; ++i) nodes_[i].bus_ = this;
}

bool MemoryBus::passes(const CanFilter& f, const CanFrame& frame) {
  return frame.extended() == f.extended && (frame.id & f.mask) == (f.id & f.mask);
}

bool MemoryBus::inject_next(std::size_t node, FaultKind kind, std::int64_t param) {
  if (node >= node_count_) return false;
  nodes_[node].scripted_pending_ = true;
  nodes_[node].scripted_kind_ = kind;
  nodes_[node].scripted_param_ = param;
  return true;
}

bool MemoryBus::stop_sender(std::size_t node, std::int64_t duration_ns) {
  if (node >= node_count_ || !record(FaultKind::SenderStopped, static_cast<std::uint8_t>(node), CanFrame{}, duration_ns)) {
    return false;
  }
  nodes_[node].stopped_until_ns_ = clock_.now_ns() + duration_ns;
  return true;
}

bool MemoryBus::force_bus_off(std::size_t node, std::int64_t duration_ns) {
  if (node >= node_count_ || !record(FaultKind::BusOff, static_cast<std::uint8_t>(node), CanFrame{}, duration_ns)) {
    return false;
  }
  MemoryBusNode& n = nodes_[node];
  n.state_ = BusState::BusOff;
  n.bus_off_until_ns_ = clock_.now_ns() + duration_ns;
  ++n.stats_.bus_off_events;
  ++n.stats_.error_frames;
  return true;
}

bool MemoryBus::record(FaultKind kind, std::uint8_t node, const CanFrame& frame, std::int64_t param) {
  if (log_size_ == kFaultLogCapacity) {
    ++stats_.faults_suppressed;
    return false;
  }
  FaultEvent& e = log_[log_size_++];
  e.kind = kind;
  e.node = node;
  e.frame = frame;
  e.time_ns = clock_.now_ns();
  e.param = param;
  ++stats_.faults[static_cast<std::size_t>(kind)];
  return true;
}

bool MemoryBus::choose_fault(const MemoryBusNode& sender, const CanFrame& frame, FaultKind& kind, std::int64_t& param) {
  if (sender.scripted_pending_) {
    kind = sender.scripted_kind_;
    param = sender.scripted_param_;
    return true;
  }
  if (paused_ || (faults_.target.mask != 0 && !passes(faults_.target, frame))) return false;
  // One draw per eligible frame, whatever the rates: the stream depends only on the send order.
  const std::uint64_t r = rng_.below(1000000);
  const std::uint64_t detail = rng_.next();
  if (clean_since_fault_ < faults_.min_gap_frames) {
    ++clean_since_fault_;
    return false;
  }
  std::uint64_t edge = 0;
  for (std::size_t k = 0; k < kFaultKindCount; ++k) {
    edge += faults_.rate_ppm[k];
    if (r < edge) {
      kind = static_cast<FaultKind>(k);
      switch (kind) {
        case FaultKind::Delay: {
          const std::int64_t span = faults_.delay_max_ns - faults_.delay_min_ns;
          param = faults_.delay_min_ns + (span > 0 ? static_cast<std::int64_t>(detail % static_cast<std::uint64_t>(span + 1)) : 0);
          break;
        }
        case FaultKind::Corrupt: {
          if (frame.dlc == 0 || frame.remote()) return false;  // no data byte to corrupt
          const std::uint64_t byte = detail % frame.dlc;
          const std::uint64_t mask = 1 + (detail >> 8) % 255;
          param = static_cast<std::int64_t>(byte | (mask << 8));
          break;
        }
        case FaultKind::SenderStopped: param = faults_.stop_ns; break;
        case FaultKind::BusOff: param = faults_.bus_off_ns; break;
        default: param = 0; break;
      }
      clean_since_fault_ = 0;
      return true;
    }
  }
  ++clean_since_fault_;
  return false;
}

std::int64_t MemoryBus::sender_backlog_until(std::uint8_t sender) const {
  std::int64_t until = -1;
  for (const Pending& p : pending_) {
    if (p.used && !p.held && p.sender == sender && p.release_ns > until) until = p.release_ns;
  }
  return until;
}

std::size_t MemoryBus::pending() const {
  std::size_t n = 0;
  for (const Pending& p : pending_) n += p.used ? 1u : 0u;
  return n;
}

bool MemoryBus::enqueue(std::uint8_t sender, const CanFrame& frame, std::int64_t release_ns, bool held) {
  for (Pending& p : pending_) {
    if (!p.used) {
      p.frame = frame;
      p.release_ns = release_ns;
      p.sequence = sequence_++;
      p.sender = sender;
      p.used = true;
      p.held = held;
      clean_since_fault_ = 0;
      return true;
    }
  }
  ++clean_since_fault_;
  return false;
}

void MemoryBus::deliver(std::uint8_t sender, const CanFrame& frame, std::int64_t time_ns) {
  for (std::size_t i = 0; i < node_count_; ++i) {
    if (i == sender) continue;
    const std::size_t before = nodes_[i].rx_size_;
    nodes_[i].push(frame, time_ns);
    if (nodes_[i].rx_size_ != before) ++stats_.deliveries;
  }
  release_held_after(sender, frame.id, frame.extended());
}

// Reorder: a held frame goes right after the sender's next frame with its identifier.
void MemoryBus::release_held_after(std::uint8_t sender, std::uint32_t id, bool extended) {
  for (Pending& p : pending_) {
    if (p.used && p.held && p.sender == sender && p.frame.id == id && p.frame.extended() == extended) {
      p.used = false;
      const CanFrame held = p.frame;
      for (std::size_t i = 0; i < node_count_; ++i) {
        if (i == sender) continue;
        const std::size_t before = nodes_[i].rx_size_;
        nodes_[i].push(held, clock_.now_ns());
        if (nodes_[i].rx_size_ != before) ++stats_.deliveries;
      }
    }
  }
}

void MemoryBus::deliver_due(std::int64_t now_ns) {
  for (;;) {
    Pending* next = nullptr;
    for (Pending& p : pending_) {
      if (!p.used || p.held || p.release_ns > now_ns) continue;
      if (next == nullptr || p.release_ns < next->release_ns ||
          (p.release_ns == next->release_ns && p.sequence < next->sequence)) {
        next = &p;
      }
    }
    if (next == nullptr) return;
    next->used = false;
    deliver(next->sender, next->frame, next->release_ns);
  }
}

void MemoryBus::flush(bool release_held) {
  const std::int64_t now = clock_.now_ns();
  deliver_due(now);
  if (!release_held) return;
  for (Pending& p : pending_) {
    if (p.used && p.held) {
      p.used = false;
      for (std::size_t i = 0; i < node_count_; ++i) {
        if (i != p.sender) nodes_[i].push(p.frame, now);
      }
    }
  }
}

SendResult MemoryBus::transmit(MemoryBusNode& sender, const CanFrame& frame) {
  const std::int64_t now = clock_.now_ns();
  deliver_due(now);
  if (!on_bus(sender.state_)) return SendResult::Error;
  if (!frame.well_formed() || frame.error()) return SendResult::Error;
  const std::uint8_t me = sender.index_;
  if (now < sender.stopped_until_ns_) {
    ++stats_.swallowed;
    ++stats_.frames_sent;
    return SendResult::Sent;
  }

  FaultKind kind = FaultKind::Drop;
  std::int64_t param = 0;
  const bool scripted = sender.scripted_pending_;
  bool faulted = choose_fault(sender, frame, kind, param);
  sender.scripted_pending_ = false;
  if (faulted && kind == FaultKind::Corrupt && (frame.dlc == 0 || frame.remote())) faulted = false;
  if (faulted && scripted && kind == FaultKind::Corrupt) {
    // A scripted corruption's param is the byte (mod DLC) and the mask (0 means 0xFF).
    const std::int64_t byte = (param & 0xFF) % frame.dlc;
    const std::int64_t mask = (param >> 8) & 0xFF;
    param = byte | ((mask == 0 ? 0xFF : mask) << 8);
  }

  if (faulted && log_size_ == kFaultLogCapacity) {
    // The log is full: a fault must never happen unrecorded, so this frame goes out clean.
    ++stats_.faults_suppressed;
    faulted = false;
  }

  const std::int64_t backlog = sender_backlog_until(me);
  const std::int64_t release = backlog > now ? backlog : now;
  if (faulted && (kind == FaultKind::Delay || kind == FaultKind::Reorder)) {
    const bool held = kind == FaultKind::Reorder;
    const std::int64_t at = held ? now : release + (param > 0 ? param : 0);
    if (!enqueue(me, frame, at, held)) return SendResult::QueueFull;
    (void)record(kind, me, frame, param);
    ++stats_.frames_sent;
    return SendResult::Sent;
  }
  const std::size_t copies = faulted && kind == FaultKind::Duplicate ? 2u : 1u;
  if (backlog > now && pending() + copies > kPendingCapacity) return SendResult::QueueFull;
  if (faulted) (void)record(kind, me, frame, param);

  CanFrame wire = frame;
  if (faulted) {
    switch (kind) {
      case FaultKind::BusOff:
        sender.state_ = BusState::BusOff;
        sender.bus_off_until_ns_ = now + param;
        ++sender.stats_.bus_off_events;
        ++sender.stats_.error_frames;
        return SendResult::Error;
      case FaultKind::SenderStopped:
        sender.stopped_until_ns_ = now + param;
        ++stats_.swallowed;
        ++stats_.frames_sent;
        return SendResult::Sent;
      case FaultKind::Drop:
        ++stats_.frames_sent;
        return SendResult::Sent;
      case FaultKind::Corrupt:
        wire.data[param & 0xFF] = static_cast<std::uint8_t>(wire.data[param & 0xFF] ^ ((param >> 8) & 0xFF));
        break;
      default: break;
    }
  }
  ++stats_.frames_sent;
  if (backlog > now) {
    // Behind a delayed frame of the same sender: keep the sender's order.
    // Room was checked above.
    for (std::size_t c = 0; c < copies; ++c) (void)enqueue(me, wire, release, false);
    return SendResult::Sent;
  }
  deliver(me, wire, now);
  if (faulted && kind == FaultKind::Duplicate) deliver(me, wire, now);
  return SendResult::Sent;
}

}  // namespace cmpc::hal
