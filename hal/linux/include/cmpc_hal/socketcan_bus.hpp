// The CanBus over Linux SocketCAN (CAN_RAW): one socket bound to one interface by name.
// Non-blocking throughout; kernel receive timestamps (SO_TIMESTAMPNS) converted to
// CLOCK_MONOTONIC; error frames enabled and folded into counters and the bus state; receive-queue
// drops from SO_RXQ_OVFL (the kernel reports them with the next frame it queues, so rx_overflows
// catches up when traffic resumes). No exceptions; open() reports failures as a status naming the interface.
#pragma once
#include <cstddef>
#include <cstdint>

#include "cmpc_hal/can_bus.hpp"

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
  // and filters. BusOff: the kernel restarts the controller (restart-ms, or `ip link set canX type
  // can restart`) and reports it with an error frame that receive() consumes; until then false.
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

 private:
  enum class ReadStep : std::uint8_t { Data, ErrorFrame, Empty, Failed };

  ReadStep read_one(TimestampedFrame& out);
  void handle_error_frame(std::uint32_t can_id, const std::uint8_t* data);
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
