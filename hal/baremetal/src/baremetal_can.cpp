// BareMetalCanBus / BareMetalClock: the interface logic above the port functions.
#include "cmpc_hal/baremetal_can.hpp"

#include "cmpc_hal/baremetal_port.h"

namespace cmpc::hal {
namespace {

constexpr int kMaxErrorFramesPerReceive = 16;  // bounded work per call, even on a noisy bus

BusState from_port(std::uint8_t s) {
  switch (s) {
    case CMPC_PORT_CAN_ACTIVE: return BusState::Active;
    case CMPC_PORT_CAN_WARNING: return BusState::Warning;
    case CMPC_PORT_CAN_PASSIVE: return BusState::Passive;
    case CMPC_PORT_CAN_BUS_OFF: return BusState::BusOff;
    default: return BusState::Down;
  }
}

}  // namespace

bool BareMetalCanBus::open(std::uint32_t bitrate) {
  opened_ = cmpc_port_can_init(bitrate) == 0;
  if (!opened_) {
    state_ = BusState::Down;
    return false;
  }
  cmpc_port_can_status st{};
  cmpc_port_can_get_status(&st);
  last_overruns_ = st.rx_overruns;
  refresh_status();
  return state_ != BusState::Down;
}

void BareMetalCanBus::refresh_status() {
  if (!opened_) {
    state_ = BusState::Down;
    return;
  }
  cmpc_port_can_status st{};
  cmpc_port_can_get_status(&st);
  const BusState next = from_port(st.state);
  if (next != state_) {
    if (next == BusState::BusOff) ++stats_.bus_off_events;
    if (next == BusState::Warning) ++stats_.warning_events;
    if (next == BusState::Passive) ++stats_.passive_events;
  }
  state_ = next;
  stats_.tx_error_counter = st.tx_errors;
  stats_.rx_error_counter = st.rx_errors;
  // Unsigned difference: correct across the port counter's wrap.
  stats_.rx_overflows += static_cast<std::uint32_t>(st.rx_overruns - last_overruns_);
  last_overruns_ = st.rx_overruns;
}

SendResult BareMetalCanBus::send(const CanFrame& frame) {
  refresh_status();
  if (!frame.well_formed() || frame.error() || state_ == BusState::BusOff || state_ == BusState::Down) {
    ++stats_.tx_rejected;
    return SendResult::Error;
  }
  cmpc_port_frame pf{};
  pf.id = frame.id;
  pf.dlc = frame.dlc;
  pf.flags = frame.flags;
  for (int i = 0; i < 8; ++i) pf.data[i] = frame.data[i];
  pf.rx_time_ns = -1;
  const int r = cmpc_port_can_tx(&pf);
  if (r == 1) {
    ++stats_.frames_out;
    return SendResult::Sent;
  }
  ++stats_.tx_rejected;
  return r == 0 ? SendResult::QueueFull : SendResult::Error;
}

ReceiveResult BareMetalCanBus::receive(TimestampedFrame& out) {
  refresh_status();
  if (state_ == BusState::Down) {
    ++stats_.rx_errors;
    return ReceiveResult::Error;
  }
  for (int i = 0; i < kMaxErrorFramesPerReceive; ++i) {
    cmpc_port_frame pf{};
    const int r = cmpc_port_can_rx(&pf);
    if (r == 0) return ReceiveResult::Empty;
    if (r < 0) {
      ++stats_.rx_errors;
      return ReceiveResult::Error;
    }
    if ((pf.flags & CanFrame::kError) != 0) {
      ++stats_.error_frames;
      refresh_status();
      continue;
    }
    CanFrame f;
    f.id = pf.id;
    f.dlc = pf.dlc > CanFrame::kMaxDlc ? CanFrame::kMaxDlc : pf.dlc;  // the decoder checks DLC 8 anyway
    f.flags = static_cast<std::uint8_t>(pf.flags & (CanFrame::kExtended | CanFrame::kRemote));
    for (int k = 0; k < 8; ++k) f.data[k] = k < f.dlc ? pf.data[k] : 0;
    out.frame = f;
    out.rx_time_ns = pf.rx_time_ns >= 0 ? pf.rx_time_ns : cmpc_port_timer_now_ns();
    ++stats_.frames_in;
    return ReceiveResult::Frame;
  }
  return ReceiveResult::Empty;  // only error frames this call; the next call goes on
}

bool BareMetalCanBus::set_filters(const CanFilter* filters, std::size_t count) {
  if (count > kMaxFilters || (count > 0 && filters == nullptr)) return false;
  if (cmpc_port_can_filters_clear() != 0) return false;
  for (std::size_t i = 0; i < count; ++i) {
    if (cmpc_port_can_set_filter(static_cast<std::uint8_t>(i), filters[i].id, filters[i].mask,
                                 filters[i].extended ? 1 : 0) != 0) {
      return false;
    }
  }
  return true;
}

bool BareMetalCanBus::recover() {
  refresh_status();
  if (on_bus(state_)) return true;
  if (!opened_) return false;
  if (cmpc_port_can_restart() != 0) return false;
  refresh_status();
  if (on_bus(state_)) {
    ++stats_.recoveries;
    return true;
  }
  return false;
}

std::int64_t BareMetalClock::now_ns() const { return cmpc_port_timer_now_ns(); }

bool BareMetalClock::sleep_until(std::int64_t deadline_ns) {
  while (cmpc_port_timer_now_ns() < deadline_ns) cmpc_port_idle();
  return true;
}

}  // namespace cmpc::hal
