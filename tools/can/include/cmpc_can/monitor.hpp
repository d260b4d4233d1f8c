// `cmpc-can monitor`: the controller's health as it happens, from its own frames on the bus --
// the state, the latched causes and this tick's faults by name (ControllerStatus), the setpoint
// with its Hold and Stop bits (ZmpSetpoint), the fault counters (ControllerCounters) and every
// counter the diagnostics pages carry (ControllerDiagnostics), plus what the monitor's own
// receiver made of each message (E2E classes). From an interface (SocketCAN) or a candump log
// (a file, or - for stdin: `candump -L vcan0 | cmpc-can monitor -`).
#pragma once
#include <cstdint>
#include <string>

#include "cmpc_hal/can_frame.hpp"
#include "cmpc_hal/can_protocol.hpp"

namespace cmpc::can {

class Monitor {
 public:
  explicit Monitor(const proto::ProtocolConfig& config);
  void on_frame(const hal::TimestampedFrame& f);
  // The view as text, one screen (no terminal codes).
  std::string render() const;

  bool has_status() const { return has_status_; }
  const proto::ControllerStatusMsg& status() const { return status_; }
  std::uint64_t diagnostic(proto::DiagnosticPage p) const { return diag_[static_cast<std::size_t>(p)]; }
  std::uint64_t frames() const { return frames_; }

 private:
  proto::ProtocolReceiver rx_;
  proto::ControllerStatusMsg status_{};
  proto::ZmpSetpointMsg setpoint_{};
  proto::ControllerCountersMsg counters_{};
  std::uint64_t diag_[proto::kDiagnosticPageCount] = {};
  bool diag_seen_[proto::kDiagnosticPageCount] = {};
  std::int64_t last_ns_ = 0, status_ns_ = 0, setpoint_ns_ = 0;
  std::uint64_t frames_ = 0, rejected_ = 0, foreign_ = 0, setpoints_ = 0, statuses_ = 0;
  bool heartbeat_enable_ = false;
  bool has_status_ = false, has_setpoint_ = false, has_counters_ = false, has_heartbeat_ = false;
};

struct MonitorOptions {
  std::string log;        // a candump -L log, "-" for stdin; empty: iface
  std::string iface;      // a SocketCAN interface
  double duration_s = 0;  // interface: stop after this long (0: at SIGINT/SIGTERM)
};

// Exit codes as cmpc-can's: 0 done, 2 bad input (unreadable log, malformed lines are counted and
// named), 3 interface missing. On a terminal the view refreshes in place at 10 Hz; otherwise it is
// printed once, at the end (SIGINT/SIGTERM end the run with the last view).
int run_monitor(const proto::ProtocolConfig& config, const MonitorOptions& o);

}  // namespace cmpc::can
