#include "cmpc_can/monitor.hpp"

#include <poll.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <iostream>

#include "cmpc_can/candump.hpp"
#include "cmpc_can/signal_format.hpp"
#include "cmpc_hal/socketcan_bus.hpp"

namespace cmpc::can {

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

const proto::SignalSpec& status_signal(std::size_t i) { return proto::signal(proto::Message::ControllerStatus, i); }

std::string seconds(std::int64_t ns) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3f s", static_cast<double>(ns) * 1e-9);
  return b;
}

// Refreshes a terminal in place (cursor home, clear) at most every 100 ms; prints nothing
// elsewhere until the end.
class Screen {
 public:
  Screen() : tty_(isatty(STDOUT_FILENO) != 0) {}
  void maybe_show(const Monitor& m) {
    const auto now = std::chrono::steady_clock::now();
    if (!tty_ || now - last_ < std::chrono::milliseconds(100)) return;
    last_ = now;
    show(m);
  }
  void show(const Monitor& m) {
    if (tty_) std::fputs("\x1b[H\x1b[2J", stdout);
    std::fputs(m.render().c_str(), stdout);
    std::fflush(stdout);
  }

 private:
  bool tty_;
  std::chrono::steady_clock::time_point last_{};
};

int monitor_log(const proto::ProtocolConfig& config, const std::string& path) {
  std::ifstream file;
  if (path != "-") {
    file.open(path);
    if (!file) {
      std::cerr << "cmpc-can: cannot read " << path << "\n";
      return 2;
    }
  }
  std::istream& in = path == "-" ? std::cin : file;
  CandumpReader reader(in);
  CandumpRecord r;
  Monitor m(config);
  Screen screen;
  while (!g_stop && reader.next(r)) {
    hal::TimestampedFrame f;
    f.frame = r.frame;
    f.rx_time_ns = r.time_ns;
    m.on_frame(f);
    screen.maybe_show(m);
  }
  screen.show(m);
  if (in.bad()) {
    std::cerr << "cmpc-can: " << path << ": read error\n";
    return 2;
  }
  if (reader.counts().first_bad_line != 0)
    std::cerr << "cmpc-can: " << path << ": line " << reader.counts().first_bad_line
              << " is not a candump -l frame (skipped)\n";
  return 0;
}

int monitor_iface(const proto::ProtocolConfig& config, const MonitorOptions& o) {
  hal::SocketCanOpenResult opened = hal::SocketCanBus::open(o.iface.c_str());
  if (!opened.ok()) {
    char line[160];
    std::cerr << "cmpc-can: " << hal::describe(opened, line, sizeof line) << "\n";
    return 3;
  }
  Monitor m(config);
  Screen screen;
  const auto start = std::chrono::steady_clock::now();
  while (!g_stop) {
    if (o.duration_s > 0 && std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() >= o.duration_s)
      break;
    pollfd p{opened.bus.native_handle(), POLLIN, 0};
    (void)poll(&p, 1, 100);
    hal::TimestampedFrame f;
    // Bounded per wake-up, so that the view refreshes under a babbling bus too.
    for (int n = 0; n < 1000 && opened.bus.receive(f) == hal::ReceiveResult::Frame; ++n) m.on_frame(f);
    screen.maybe_show(m);
  }
  screen.show(m);
  return 0;
}

}  // namespace

Monitor::Monitor(const proto::ProtocolConfig& config) : rx_(config) { rx_.reset(0); }

void Monitor::on_frame(const hal::TimestampedFrame& f) {
  ++frames_;
  last_ns_ = f.rx_time_ns;
  proto::DecodedFrame d;
  const proto::RxVerdict v = rx_.receive(f, d);
  rx_.poll(f.rx_time_ns);
  if (v.status == proto::DecodeStatus::UnknownId || v.status == proto::DecodeStatus::NotData) {
    ++foreign_;
    return;
  }
  if (!v.usable()) {
    ++rejected_;
    return;
  }
  proto::ControllerStatusMsg st;
  proto::ZmpSetpointMsg sp;
  proto::ControllerCountersMsg cm;
  proto::ControllerDiagnosticsMsg dm;
  proto::SupervisorHeartbeatMsg hb;
  if (proto::unpack(d, st)) {
    status_ = st;
    status_ns_ = f.rx_time_ns;
    has_status_ = true;
    ++statuses_;
  } else if (proto::unpack(d, sp)) {
    setpoint_ = sp;
    setpoint_ns_ = f.rx_time_ns;
    has_setpoint_ = true;
    ++setpoints_;
  } else if (proto::unpack(d, cm)) {
    counters_ = cm;
    has_counters_ = true;
  } else if (proto::unpack(d, dm)) {
    diag_[static_cast<std::size_t>(dm.page)] = dm.value;
    diag_seen_[static_cast<std::size_t>(dm.page)] = true;
  } else if (proto::unpack(d, hb)) {
    heartbeat_enable_ = hb.enable_request;
    has_heartbeat_ = true;
  }
}

std::string Monitor::render() const {
  std::string s = "cmpc-can monitor: " + std::to_string(frames_) + " frames (" + std::to_string(rejected_) +
                  " rejected, " + std::to_string(foreign_) + " not the protocol's), bus time " + seconds(last_ns_) +
                  "\n";
  if (!has_status_) {
    s += "controller: no ControllerStatus yet\n";
  } else {
    s += "state    " + value_name(status_signal(0), static_cast<std::int64_t>(status_.state)) + "   (status " +
         std::to_string(statuses_) + ", last at " + seconds(status_ns_) + ")\n";
    const std::string latched = value_name(status_signal(2), status_.latched);
    const std::string faults = value_name(status_signal(1), status_.fault_flags);
    s += "latched  " + (latched.empty() ? std::string("-") : latched) + "\n";
    s += "faults   " + (faults.empty() ? std::string("-") : faults) + "\n";
    s += "solve    " + std::to_string(status_.iterations) + " iterations, previous tick " +
         std::to_string(status_.tick_time_us) + " us\n";
  }
  if (has_setpoint_) {
    s += "setpoint x " + number(setpoint_.x_m, 6) + " m, y " + number(setpoint_.y_m, 6) + " m" +
         (setpoint_.hold ? "  HOLD" : "") + (setpoint_.stop ? "  STOP" : "") + "   (" + std::to_string(setpoints_) +
         ", last at " + seconds(setpoint_ns_) + ")\n";
  } else {
    s += "setpoint none\n";
  }
  s += "supervisor heartbeat " +
       std::string(has_heartbeat_ ? (heartbeat_enable_ ? "enable requested" : "enable withdrawn") : "not seen") + "\n";
  if (has_counters_)
    s += "counters deadline_overruns " + std::to_string(counters_.deadline_overruns) + ", bound_violations " +
         std::to_string(counters_.bound_violations) + "\n";
  s += "diagnostics (ControllerDiagnostics pages seen):\n";
  int col = 0;
  for (std::size_t p = 0; p < proto::kDiagnosticPageCount; ++p) {
    if (!diag_seen_[p]) continue;
    char b[96];
    std::snprintf(b, sizeof b, "  %-22s %10s", proto::kDiagnosticPageNames[p],
                  format_diagnostic(static_cast<proto::DiagnosticPage>(p), diag_[p], false).c_str());
    s += b;
    if (++col % 3 == 0) s += "\n";
  }
  if (col % 3 != 0) s += "\n";
  s += "E2E as this monitor received it (ok / corrupted / repeated / wrong sequence / lost / stale / rejected):\n";
  for (const proto::MessageSpec& m : proto::kMessages) {
    const proto::E2eCounters& c = rx_.monitor(m.message).counters();
    if (c.ok + c.corrupted + c.repeated + c.wrong_sequence + c.rejected == 0) continue;
    char b[160];
    std::snprintf(b, sizeof b, "  %-22s %llu / %llu / %llu / %llu / %llu / %llu / %llu\n", m.name,
                  static_cast<unsigned long long>(c.ok), static_cast<unsigned long long>(c.corrupted),
                  static_cast<unsigned long long>(c.repeated), static_cast<unsigned long long>(c.wrong_sequence),
                  static_cast<unsigned long long>(c.lost), static_cast<unsigned long long>(c.stale_events),
                  static_cast<unsigned long long>(c.rejected));
    s += b;
  }
  return s;
}

int run_monitor(const proto::ProtocolConfig& config, const MonitorOptions& o) {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  return o.log.empty() ? monitor_iface(config, o) : monitor_log(config, o.log);
}

}  // namespace cmpc::can
