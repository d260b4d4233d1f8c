#include "cmpc_hal/socketcan_bus.hpp"

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/uio.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <ctime>

namespace cmpc::hal {
namespace {

std::int64_t clock_ns(clockid_t id) {
  timespec ts{};
  clock_gettime(id, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

bool copy_name(const char* name, char (&out)[SocketCanBus::kNameCapacity]) {
  if (name == nullptr) return false;
  const std::size_t n = std::strlen(name);
  if (n == 0 || n >= SocketCanBus::kNameCapacity) return false;
  std::memcpy(out, name, n + 1);
  return true;
}

// Interface index and IFF_ flags by name through an AF_CAN socket's ioctl; 0 when absent.
int interface_index(int fd, const char* name, short* flags) {
  ifreq ifr{};
  std::memcpy(ifr.ifr_name, name, std::strlen(name) + 1);
  if (ioctl(fd, SIOCGIFINDEX, &ifr) < 0) return 0;
  const int index = ifr.ifr_ifindex;
  if (flags != nullptr) {
    ifreq fr{};
    std::memcpy(fr.ifr_name, name, std::strlen(name) + 1);
    *flags = ioctl(fd, SIOCGIFFLAGS, &fr) < 0 ? short{0} : fr.ifr_flags;
  }
  return index;
}

bool set_int_option(int fd, int level, int option, int value) {
  return setsockopt(fd, level, option, &value, sizeof(value)) == 0;
}

bool interface_failed(int err) { return err == ENETDOWN || err == ENODEV || err == ENXIO; }

// A change of CLOCK_MONOTONIC - CLOCK_REALTIME beyond 1 ms plus the most NTP's slew can add
// (500 ppm of the time since the offset was sampled) is a step of the wall clock (settimeofday,
// an NTP step).
constexpr std::int64_t kClockStepNs = 1000000;
constexpr std::int64_t kMaxSlewDivisor = 2000;  // 1 / 500 ppm

// The controller state an error frame's controller byte (data[1]) reports, as can_dev's
// can_change_state() writes it: the worse of the TX and RX sides, or the return to error-active.
bool state_from_ctrl(std::uint8_t ctrl, BusState& out) {
  if ((ctrl & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) != 0) out = BusState::Passive;
  else if ((ctrl & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING)) != 0) out = BusState::Warning;
  else if ((ctrl & CAN_ERR_CRTL_ACTIVE) != 0) out = BusState::Active;
  else return false;
  return true;
}

}  // namespace

const char* to_string(SocketCanOpenStatus s) {
  switch (s) {
    case SocketCanOpenStatus::Ok: return "ok";
    case SocketCanOpenStatus::BadName: return "bad interface name: empty, or longer than the kernel's 15 characters (IFNAMSIZ - 1)";
    case SocketCanOpenStatus::NoCanSupport: return "the kernel has no CAN support (AF_CAN)";
    case SocketCanOpenStatus::NoSuchInterface: return "no such interface";
    case SocketCanOpenStatus::SocketError: return "socket setup failed";
  }
  return "unknown";
}

const char* describe(const SocketCanOpenResult& r, char* buffer, std::size_t size) {
  if (buffer == nullptr || size == 0) return buffer;
  if (r.ok()) {
    std::snprintf(buffer, size, "CAN interface '%s' open", r.interface_name);
  } else if (r.status == SocketCanOpenStatus::BadName) {
    // The name as given does not fit the result's buffer: say what is wrong with it, not the name.
    std::snprintf(buffer, size, "cannot open CAN interface: %s", to_string(r.status));
  } else {
    std::snprintf(buffer, size, "cannot open CAN interface '%s': %s (%s)", r.interface_name,
                  to_string(r.status), r.sys_errno != 0 ? std::strerror(r.sys_errno) : "-");
  }
  return buffer;
}

SocketCanOpenResult SocketCanBus::open(const char* interface_name, const SocketCanConfig& config) {
  SocketCanOpenResult r;
  if (interface_name != nullptr) {
    std::snprintf(r.interface_name, sizeof(r.interface_name), "%s", interface_name);
  }
  if (!copy_name(interface_name, r.bus.name_)) {
    r.status = SocketCanOpenStatus::BadName;
    return r;
  }
  r.bus.config_ = config;
  if (r.bus.config_.read_budget == 0) r.bus.config_.read_budget = 1;

  const int fd = socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    r.sys_errno = errno;
    r.status = (errno == EAFNOSUPPORT || errno == EPROTONOSUPPORT) ? SocketCanOpenStatus::NoCanSupport
                                                                    : SocketCanOpenStatus::SocketError;
    return r;
  }
  short flags = 0;
  const int index = interface_index(fd, r.bus.name_, &flags);
  if (index == 0) {
    r.sys_errno = ENODEV;
    r.status = SocketCanOpenStatus::NoSuchInterface;
    ::close(fd);
    return r;
  }
  // Every error class: bus-off and error-passive must reach the state, never be filtered away.
  const can_err_mask_t err_mask = CAN_ERR_MASK;
  const int own = config.receive_own ? 1 : 0;
  const int loop = config.loopback ? 1 : 0;
  bool ok = set_int_option(fd, SOL_SOCKET, SO_TIMESTAMPNS, 1) &&
            set_int_option(fd, SOL_SOCKET, SO_RXQ_OVFL, 1) &&
            setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof(err_mask)) == 0 &&
            setsockopt(fd, SOL_CAN_RAW, CAN_RAW_LOOPBACK, &loop, sizeof(loop)) == 0 &&
            setsockopt(fd, SOL_CAN_RAW, CAN_RAW_RECV_OWN_MSGS, &own, sizeof(own)) == 0;
  if (ok && config.rcvbuf_bytes > 0) ok = set_int_option(fd, SOL_SOCKET, SO_RCVBUF, config.rcvbuf_bytes);
  if (ok && config.sndbuf_bytes > 0) ok = set_int_option(fd, SOL_SOCKET, SO_SNDBUF, config.sndbuf_bytes);
  if (ok) ok = r.bus.apply_filters(fd);
  if (ok) {
    sockaddr_can addr{};
    addr.can_family = AF_CAN;
    addr.can_ifindex = index;
    ok = bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)) == 0;
  }
  if (!ok) {
    r.sys_errno = errno;
    r.status = (errno == ENODEV) ? SocketCanOpenStatus::NoSuchInterface : SocketCanOpenStatus::SocketError;
    ::close(fd);
    return r;
  }
  r.bus.fd_ = fd;
  r.bus.ifindex_ = index;
  r.bus.state_ = (flags & IFF_UP) != 0 ? BusState::Active : BusState::Down;
  r.bus.sample_realtime_offset();
  // A controller may already be warning, passive or bus-off (the kernel keeps its state across
  // opens); a failed query leaves the state to the error frames.
  if (query_can_link(index, r.bus.link_) == 0 && r.bus.link_.is_controller && r.bus.link_.has_state && r.bus.link_.up) {
    r.bus.set_state(r.bus.link_.state);
    r.bus.stats_.tx_error_counter = r.bus.link_.tx_errors;
    r.bus.stats_.rx_error_counter = r.bus.link_.rx_errors;
  }
  r.status = SocketCanOpenStatus::Ok;
  return r;
}

SocketCanBus::SocketCanBus(SocketCanBus&& other) noexcept { *this = static_cast<SocketCanBus&&>(other); }

SocketCanBus& SocketCanBus::operator=(SocketCanBus&& other) noexcept {
  if (this != &other) {
    close_fd();
    fd_ = other.fd_;
    ifindex_ = other.ifindex_;
    std::memcpy(name_, other.name_, sizeof(name_));
    config_ = other.config_;
    std::memcpy(filters_, other.filters_, sizeof(filters_));
    filter_count_ = other.filter_count_;
    state_ = other.state_;
    stats_ = other.stats_;
    last_drop_count_ = other.last_drop_count_;
    last_errno_ = other.last_errno_;
    budget_exhausted_ = other.budget_exhausted_;
    clock_steps_ = other.clock_steps_;
    restart_requests_ = other.restart_requests_;
    restarts_refused_ = other.restarts_refused_;
    link_ = other.link_;
    realtime_offset_ns_ = other.realtime_offset_ns_;
    realtime_offset_at_ns_ = other.realtime_offset_at_ns_;
    realtime_offset_valid_ = other.realtime_offset_valid_;
    other.fd_ = -1;
    other.state_ = BusState::Down;
  }
  return *this;
}

SocketCanBus::~SocketCanBus() { close_fd(); }

void SocketCanBus::close_fd() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

bool SocketCanBus::apply_filters(int fd) const {
  can_filter kernel[kMaxFilters] = {};
  std::size_t n = filter_count_;
  if (n == 0) {
    // The kernel reads an empty list as "receive nothing"; ours means "receive everything".
    kernel[0].can_id = 0;
    kernel[0].can_mask = 0;
    n = 1;
  } else {
    for (std::size_t i = 0; i < n; ++i) {
      const CanFilter& f = filters_[i];
      // The EFF bit in both id and mask makes the identifier width part of the match.
      kernel[i].can_id = f.id | (f.extended ? CAN_EFF_FLAG : 0u);
      kernel[i].can_mask = f.mask | CAN_EFF_FLAG;
    }
  }
  return setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, kernel,
                    static_cast<socklen_t>(n * sizeof(can_filter))) == 0;
}

bool SocketCanBus::set_filters(const CanFilter* filters, std::size_t count) {
  if (count > kMaxFilters || (count > 0 && filters == nullptr)) return false;
  for (std::size_t i = 0; i < count; ++i) {
    const std::uint32_t width = filters[i].extended ? CanFrame::kExtendedIdMask : CanFrame::kStandardIdMask;
    if ((filters[i].id & ~width) != 0 || (filters[i].mask & ~width) != 0) return false;
  }
  CanFilter previous[kMaxFilters];
  std::memcpy(previous, filters_, sizeof(previous));
  const std::size_t previous_count = filter_count_;
  for (std::size_t i = 0; i < count; ++i) filters_[i] = filters[i];
  filter_count_ = count;
  if (fd_ >= 0 && !apply_filters(fd_)) {
    last_errno_ = errno;
    std::memcpy(filters_, previous, sizeof(previous));
    filter_count_ = previous_count;
    return false;
  }
  return true;
}

SendResult SocketCanBus::send(const CanFrame& frame) {
  if (!frame.well_formed() || frame.error() || fd_ < 0 || !on_bus(state_)) {
    ++stats_.tx_rejected;
    return SendResult::Error;
  }
  can_frame k{};
  k.can_id = frame.id | (frame.extended() ? CAN_EFF_FLAG : 0u) | (frame.remote() ? CAN_RTR_FLAG : 0u);
  k.can_dlc = frame.dlc;
  if (!frame.remote()) std::memcpy(k.data, frame.data, frame.dlc);
  const ssize_t n = ::send(fd_, &k, sizeof(k), MSG_DONTWAIT);
  if (n == static_cast<ssize_t>(sizeof(k))) {
    ++stats_.frames_out;
    return SendResult::Sent;
  }
  ++stats_.tx_rejected;
  if (n < 0) {
    last_errno_ = errno;
    if (errno == ENOBUFS || errno == EAGAIN || errno == EWOULDBLOCK) return SendResult::QueueFull;
    if (interface_failed(errno)) state_ = BusState::Down;
  }
  return SendResult::Error;
}

void SocketCanBus::set_state(BusState next) {
  if (next == state_) return;
  if (next == BusState::BusOff) ++stats_.bus_off_events;
  if (next == BusState::Warning) ++stats_.warning_events;
  if (next == BusState::Passive) ++stats_.passive_events;
  state_ = next;
}

void SocketCanBus::handle_error_frame(std::uint32_t can_id, const std::uint8_t* data) {
  ++stats_.error_frames;
  const std::uint32_t cls = can_id & CAN_ERR_MASK;
  // Drivers that read their counters put them in every error frame (sja1000, flexcan, m_can, ...).
  if ((cls & CAN_ERR_CNT) != 0) {
    stats_.tx_error_counter = data[6];
    stats_.rx_error_counter = data[7];
  }
  if ((cls & CAN_ERR_BUSOFF) != 0) {
    set_state(BusState::BusOff);
    return;
  }
  if ((cls & CAN_ERR_RESTARTED) != 0 && state_ == BusState::BusOff) {
    set_state(BusState::Active);  // a restarted controller starts from zero counts
    if ((cls & CAN_ERR_CNT) == 0) stats_.tx_error_counter = stats_.rx_error_counter = 0;
  }
  if ((cls & CAN_ERR_CRTL) != 0) {
    const std::uint8_t ctrl = data[1];
    if ((ctrl & CAN_ERR_CRTL_RX_OVERFLOW) != 0) ++stats_.rx_overflows;
    BusState next = state_;
    if (state_ != BusState::BusOff && state_ != BusState::Down && state_from_ctrl(ctrl, next)) set_state(next);
  }
}

void SocketCanBus::sample_realtime_offset() {
  realtime_offset_at_ns_ = clock_ns(CLOCK_MONOTONIC);
  realtime_offset_ns_ = realtime_offset_at_ns_ - clock_ns(CLOCK_REALTIME);
  realtime_offset_valid_ = true;
}

std::int64_t SocketCanBus::monotonic_stamp(std::int64_t real_ns) {
  const std::int64_t mono_now = clock_ns(CLOCK_MONOTONIC);
  if (real_ns < 0) return mono_now;
  // The offset sampled when the socket was last empty maps every frame that arrived since with the
  // epoch it was stamped in. A step of the wall clock since then (the offset now differs) makes
  // the epoch of each queued stamp unknown: until the queue is empty again, the read time.
  if (realtime_offset_valid_) {
    const std::int64_t drift = mono_now - clock_ns(CLOCK_REALTIME) - realtime_offset_ns_;
    const std::int64_t allowed = kClockStepNs + (mono_now - realtime_offset_at_ns_) / kMaxSlewDivisor;
    if (drift > allowed || drift < -allowed) {
      ++clock_steps_;
      realtime_offset_valid_ = false;
    }
  }
  if (!realtime_offset_valid_) return mono_now;
  const std::int64_t rx = real_ns + realtime_offset_ns_;
  return rx > mono_now ? mono_now : rx;  // never in the future
}

SocketCanBus::ReadStep SocketCanBus::read_one(TimestampedFrame& out) {
  can_frame k{};
  iovec iov{&k, sizeof(k)};
  alignas(cmsghdr) unsigned char control[CMSG_SPACE(sizeof(timespec)) + CMSG_SPACE(sizeof(std::uint32_t))];
  msghdr msg{};
  msg.msg_iov = &iov;
  msg.msg_iovlen = 1;
  msg.msg_control = control;
  msg.msg_controllen = sizeof(control);
  const ssize_t n = recvmsg(fd_, &msg, MSG_DONTWAIT);
  if (n < 0) {
    if (errno == EAGAIN || errno == EWOULDBLOCK) {
      // Empty: every later frame will be stamped after this sample.
      sample_realtime_offset();
      return ReadStep::Empty;
    }
    if (errno == EINTR) return ReadStep::Empty;
    last_errno_ = errno;
    if (interface_failed(errno)) state_ = BusState::Down;
    return ReadStep::Failed;
  }
  if (n != static_cast<ssize_t>(sizeof(k))) {
    last_errno_ = EPROTO;
    return ReadStep::Failed;
  }
  std::int64_t real_ns = -1;
  for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
    if (c->cmsg_level != SOL_SOCKET) continue;
    if (c->cmsg_type == SCM_TIMESTAMPNS) {
      timespec ts{};
      std::memcpy(&ts, CMSG_DATA(c), sizeof(ts));
      real_ns = static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
    } else if (c->cmsg_type == SO_RXQ_OVFL) {
      std::uint32_t drops = 0;
      std::memcpy(&drops, CMSG_DATA(c), sizeof(drops));
      // Cumulative per socket; unsigned difference survives wrap-around.
      stats_.rx_overflows += static_cast<std::uint32_t>(drops - last_drop_count_);
      last_drop_count_ = drops;
    }
  }
  if ((k.can_id & CAN_ERR_FLAG) != 0) {
    handle_error_frame(k.can_id, k.data);
    return ReadStep::ErrorFrame;
  }
  // Kernel stamps are CLOCK_REALTIME: onto CLOCK_MONOTONIC (monotonic_stamp says how).
  out.rx_time_ns = monotonic_stamp(real_ns);
  CanFrame& f = out.frame;
  f = CanFrame{};
  const bool ext = (k.can_id & CAN_EFF_FLAG) != 0;
  f.id = k.can_id & (ext ? CAN_EFF_MASK : CAN_SFF_MASK);
  f.flags = static_cast<std::uint8_t>((ext ? CanFrame::kExtended : 0) |
                                      ((k.can_id & CAN_RTR_FLAG) != 0 ? CanFrame::kRemote : 0));
  f.dlc = k.can_dlc > CanFrame::kMaxDlc ? CanFrame::kMaxDlc : k.can_dlc;
  if (!f.remote()) std::memcpy(f.data, k.data, f.dlc);
  return ReadStep::Data;
}

std::size_t SocketCanBus::drain(TimestampedFrame* out, std::size_t capacity) {
  if (fd_ < 0 || state_ == BusState::Down) {
    ++stats_.rx_errors;
    return 0;
  }
  std::size_t stored = 0;
  std::size_t reads = 0;
  while (stored < capacity) {
    if (reads == config_.read_budget) {
      ++budget_exhausted_;
      break;
    }
    ++reads;
    const ReadStep step = read_one(out[stored]);
    if (step == ReadStep::Data) {
      ++stored;
      ++stats_.frames_in;
    } else if (step == ReadStep::Empty) {
      break;
    } else if (step == ReadStep::Failed) {
      ++stats_.rx_errors;
      break;
    }
  }
  return stored;
}

ReceiveResult SocketCanBus::receive(TimestampedFrame& out) {
  if (fd_ < 0 || state_ == BusState::Down) {
    ++stats_.rx_errors;
    return ReceiveResult::Error;
  }
  for (std::size_t reads = 0; reads < config_.read_budget; ++reads) {
    switch (read_one(out)) {
      case ReadStep::Data: ++stats_.frames_in; return ReceiveResult::Frame;
      case ReadStep::Empty: return ReceiveResult::Empty;
      case ReadStep::Failed: ++stats_.rx_errors; return ReceiveResult::Error;
      case ReadStep::ErrorFrame: break;
    }
  }
  ++budget_exhausted_;
  return ReceiveResult::Empty;
}

bool SocketCanBus::refresh_link() {
  const int err = query_can_link(ifindex_, link_);
  if (err != 0) {
    last_errno_ = err;
    return false;
  }
  if (link_.is_controller && link_.has_state && fd_ >= 0 && state_ != BusState::Down) {
    set_state(link_.up ? link_.state : BusState::Down);
    stats_.tx_error_counter = link_.tx_errors;
    stats_.rx_error_counter = link_.rx_errors;
  }
  return true;
}

bool SocketCanBus::recover_from_bus_off() {
  // vcan and friends have no controller: their bus-off came from an injected error frame.
  if (!refresh_link() || !link_.is_controller) return false;
  if (link_.up && link_.state == BusState::BusOff && link_.restart_ms == 0 && config_.restart_after_bus_off) {
    ++restart_requests_;
    const int err = restart_can_link(ifindex_);
    if (err != 0) {
      ++restarts_refused_;
      last_errno_ = err;
      return false;
    }
    if (!refresh_link()) return false;
  }
  if (!on_bus(state_)) return false;
  ++stats_.recoveries;
  return true;
}

bool SocketCanBus::recover() {
  if (on_bus(state_)) return fd_ >= 0;
  if (name_[0] == '\0' || fd_ < 0) return false;
  if (state_ == BusState::BusOff) return recover_from_bus_off();
  // Down: a fresh socket drops any pending error and follows a re-created interface's new index.
  SocketCanOpenResult r = open(name_, config_);
  if (!r.ok()) {
    last_errno_ = r.sys_errno;
    return false;
  }
  if (filter_count_ > 0 && !r.bus.set_filters(filters_, filter_count_)) {
    last_errno_ = r.bus.last_errno_;
    return false;
  }
  if (!on_bus(r.bus.state_)) return false;
  close_fd();
  fd_ = r.bus.fd_;
  ifindex_ = r.bus.ifindex_;
  r.bus.fd_ = -1;
  last_drop_count_ = 0;
  link_ = r.bus.link_;
  set_state(r.bus.state_);
  stats_.tx_error_counter = r.bus.stats_.tx_error_counter;
  stats_.rx_error_counter = r.bus.stats_.rx_error_counter;
  ++stats_.recoveries;
  return true;
}

}  // namespace cmpc::hal
