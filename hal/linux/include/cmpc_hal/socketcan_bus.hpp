// The CanBus over Linux SocketCAN (CAN_RAW): one socket bound to one interface by name.
// Non-blocking throughout; kernel receive timestamps (SO_TIMESTAMPNS) converted to
// CLOCK_MONOTONIC; error frames enabled and folded into counters, the controller's error counters
// and the bus state (active, warning, passive, bus-off); receive-queue drops from SO_RXQ_OVFL (the
// kernel reports them with the next frame it queues, so rx_overflows catches up when traffic
// resumes). Behind a real controller (link kind "can") the interface's state, bit rate,
// restart-ms and error counters are also read over rtnetlink (can_link.hpp): at open, and in
// recover(), which is how a bus-off ends even when the kernel's error frame saying so was lost.
// No exceptions; open() reports failures as a status naming the interface.
#pragma once
#include <cstddef>
#include <cstdint>

#include "cmpc_hal/can_bus.hpp"
#include "cmpc_hal/can_link.hpp"

namespace cmpc::hal {

struct SocketCanConfig {
  // Most socket reads one receive() or drain() call makes, error frames included, so that an
  // error-frame storm cannot hold the loop.
  std::size_t read_budget = 64;
  // CAN_RAW_LOOPBACK: other sockets on this host see our frames (two processes on one vcan).
  bool loopback = true;
  // CAN_RAW_RECV_OWN_MSGS: this socket also receives what it sent.
  bool receive_own = false;
  // SO_RCVBUF / SO_SNDBUF in bytes; 0 keeps the kernel default (the kernel doubles the value).
  int rcvbuf_bytes = 0;
  int sndbuf_bytes = 0;
  // A bus-off controller whose interface has restart-ms 0 (the kernel then never restarts it):
  // recover() asks the kernel to restart it (`ip link set canX type can restart`; needs
  // CAP_NET_ADMIN, else recover() stays false and last_errno() is EPERM). With restart-ms set the
  // kernel restarts it and recover() only reads the state back.
  bool restart_after_bus_off = true;
};

enum class SocketCanOpenStatus : std::uint8_t {
  Ok = 0,
  BadName = 1,          // empty or longer than IFNAMSIZ - 1
  NoCanSupport = 2,     // socket(PF_CAN) failed: the kernel has no CAN (EAFNOSUPPORT)
  NoSuchInterface = 3,  // no network interface of that name
  SocketError = 4,      // setsockopt/bind failed (errno in the result)
};

const char* to_string(SocketCanOpenStatus s);

struct SocketCanOpenResult;

class SocketCanBus final : public CanBus {
 public:
  static constexpr std::size_t kNameCapacity = 16;  // IFNAMSIZ

  // Opens `interface_name`. An interface that exists but is down opens with state() == Down;
  // recover() brings it in once it is up.
  static SocketCanOpenResult open(const char* interface_name, const SocketCanConfig& config = {});

  SocketCanBus() = default;  // closed; every call reports Down / Error
  SocketCanBus(SocketCanBus&& other) noexcept;
  SocketCanBus& operator=(SocketCanBus&& other) noexcept;
  SocketCanBus(const SocketCanBus&) = delete;
  SocketCanBus& operator=(const SocketCanBus&) = delete;
  ~SocketCanBus() override;

  [[nodiscard]] SendResult send(const CanFrame& frame) override;
  [[nodiscard]] ReceiveResult receive(TimestampedFrame& out) override;
  [[nodiscard]] bool set_filters(const CanFilter* filters, std::size_t count) override;
  BusState state() const override { return state_; }
  // Down: re-resolves the interface, and when it is up opens a fresh socket with the same options
  // and filters. BusOff behind a controller: reads the controller's state over rtnetlink; when it
  // is back on the bus (the kernel's restart-ms restart, or an operator's `ip link set canX type
  // can restart`), true; when it is still bus-off and restart-ms is 0, requests the restart itself
  // (SocketCanConfig::restart_after_bus_off) and reads the state again. BusOff without a
  // controller (vcan: the error frames were injected): only a CAN_ERR_RESTARTED error frame,
  // which receive() consumes, ends it.
  [[nodiscard]] bool recover() override;
  const CanBusStats& stats() const override { return stats_; }

  // Reads up to `capacity` data frames (and any error frames met) within the read budget.
  // Returns the number stored; stops early when the socket is empty, the budget is spent or the
  // interface fails (then state() says so and rx_errors counts it).
  std::size_t drain(TimestampedFrame* out, std::size_t capacity);

  bool is_open() const { return fd_ >= 0; }
  const char* interface_name() const { return name_; }
  int native_handle() const { return fd_; }  // for poll(); never read or write it directly
  int last_errno() const { return last_errno_; }
  // Calls that ended because the read budget was spent with frames still pending.
  std::uint64_t budget_exhausted() const { return budget_exhausted_; }
  // Wall-clock steps seen between the kernel's receive stamps and the reads: the frames read then
  // were stamped with their read time instead (never later than it, never in the past by a step).
  std::uint64_t clock_steps() const { return clock_steps_; }
  // Restart requests recover() sent to the kernel (restart-ms 0), and how many it refused.
  std::uint64_t restart_requests() const { return restart_requests_; }
  std::uint64_t restarts_refused() const { return restarts_refused_; }

  // The interface as the kernel last described it (at open, in recover(), in refresh_link()).
  const CanLinkInfo& link() const { return link_; }
  // Reads the link now; behind a controller its state and error counters update the bus's (a
  // state change counts as if an error frame had reported it). False when the query failed.
  bool refresh_link();

 private:
  enum class ReadStep : std::uint8_t { Data, ErrorFrame, Empty, Failed };

  ReadStep read_one(TimestampedFrame& out);
  void handle_error_frame(std::uint32_t can_id, const std::uint8_t* data);
  void set_state(BusState next);
  bool recover_from_bus_off();
  std::int64_t monotonic_stamp(std::int64_t realtime_ns);
  void sample_realtime_offset();
  bool apply_filters(int fd) const;
  void close_fd();

  int fd_ = -1;
  int ifindex_ = 0;
  char name_[kNameCapacity] = {};
  SocketCanConfig config_{};
  CanFilter filters_[kMaxFilters] = {};
  std::size_t filter_count_ = 0;
  BusState state_ = BusState::Down;
  CanBusStats stats_{};
  std::uint32_t last_drop_count_ = 0;
  int last_errno_ = 0;
  std::uint64_t budget_exhausted_ = 0;
  std::uint64_t clock_steps_ = 0;
  std::uint64_t restart_requests_ = 0;
  std::uint64_t restarts_refused_ = 0;
  CanLinkInfo link_{};
  // CLOCK_MONOTONIC - CLOCK_REALTIME, sampled when the socket was last found empty (0: not yet).
  std::int64_t realtime_offset_ns_ = 0;
  std::int64_t realtime_offset_at_ns_ = 0;  // CLOCK_MONOTONIC when it was sampled
  bool realtime_offset_valid_ = false;

  friend struct SocketCanOpenResult;
};

struct SocketCanOpenResult {
  SocketCanOpenStatus status = SocketCanOpenStatus::SocketError;
  int sys_errno = 0;
  char interface_name[SocketCanBus::kNameCapacity] = {};
  SocketCanBus bus;  // open only when ok()

  bool ok() const { return status == SocketCanOpenStatus::Ok; }
};

// One line for a failed open, e.g. "cannot open CAN interface 'vcan9': no such interface (No such
// device)". Writes at most `size` bytes including the terminator; returns `buffer`.
const char* describe(const SocketCanOpenResult& result, char* buffer, std::size_t size);

}  // namespace cmpc::hal
