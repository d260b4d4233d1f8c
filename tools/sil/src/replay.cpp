#include "cmpc_sil/replay.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <stdexcept>

#include "cmpc_can/candump.hpp"
#include "cmpc_fw/control_loop.hpp"
#include "cmpc_fw/loop_dispatch.hpp"
#include "cmpc_hal/fake_clock.hpp"
#include "cmpc_tools/atomic_output.hpp"

namespace cmpc::sil {

namespace {

// A CanBus that hands out a recorded log as time passes and keeps what is sent.
class LogBus final : public hal::CanBus {
 public:
  LogBus(const std::vector<hal::TimestampedFrame>& log, const hal::MonotonicClock& clock) : log_(log), clock_(clock) {}
  hal::SendResult send(const hal::CanFrame& f) override {
    sent_.push_back(f);
    ++stats_.frames_out;
    return hal::SendResult::Sent;
  }
  hal::ReceiveResult receive(hal::TimestampedFrame& out) override {
    if (lockstep_) {
      if (next_ >= limit_) return hal::ReceiveResult::Empty;
      out = log_[next_++];
      out.rx_time_ns = clock_.now_ns();
      ++stats_.frames_in;
      return hal::ReceiveResult::Frame;
    }
    if (next_ >= log_.size() || log_[next_].rx_time_ns > clock_.now_ns()) return hal::ReceiveResult::Empty;
    out = log_[next_++];
    ++stats_.frames_in;
    return hal::ReceiveResult::Frame;
  }
  bool set_filters(const hal::CanFilter*, std::size_t count) override { return count <= kMaxFilters; }
  hal::BusState state() const override { return hal::BusState::Active; }
  bool recover() override { return true; }
  const hal::CanBusStats& stats() const override { return stats_; }
  std::vector<hal::CanFrame>& sent() { return sent_; }
  // Lock-step: frames are handed out by index (up to `limit`), stamped with the clock's now.
  void set_lockstep_limit(std::size_t limit) {
    lockstep_ = true;
    limit_ = limit < log_.size() ? limit : log_.size();
  }

 private:
  const std::vector<hal::TimestampedFrame>& log_;
  const hal::MonotonicClock& clock_;
  std::size_t next_ = 0;
  std::size_t limit_ = 0;
  bool lockstep_ = false;
  std::vector<hal::CanFrame> sent_;
  hal::CanBusStats stats_{};
};

bool decode_setpoint(const proto::ProtocolConfig& pc, const hal::CanFrame& f, ReplaySetpoint& s) {
  proto::DecodedFrame d;
  proto::ZmpSetpointMsg sp;
  if (proto::decode(pc, f, d) != proto::DecodeStatus::Ok || !proto::unpack(d, sp)) return false;
  s.x = sp.x_m;
  s.y = sp.y_m;
  s.counter = d.counter;
  return true;
}

// A logged frame that is not a setpoint the replay can read: counted when it is a data frame at the
// setpoint's identifier (its own setpoint, damaged), so that it is never silently left uncompared.
void note_undecodable(const proto::ProtocolConfig& pc, const hal::CanFrame& f, std::size_t i, ReplayResult& r) {
  if (f.flags != 0 || f.id != proto::can_id(pc, proto::Message::ZmpSetpoint)) return;
  proto::DecodedFrame d;
  const proto::DecodeStatus st = proto::decode(pc, f, d);
  if (++r.undecodable == 1) {
    r.first_undecodable_frame = i + 1;
    r.first_undecodable_status = st;
  }
}

bool is_trigger(const proto::ProtocolConfig& pc, const hal::CanFrame& f) { return proto::is_burst_end(pc, f); }

// Matches each logged setpoint with the replayed one of its alive counter at its tick or up to 3
// before, and records the differences.
void match(ReplayResult& r) {
  std::size_t j = 0;  // replayed entries are in tick order
  for (const ReplaySetpoint& l : r.logged) {
    while (j < r.replayed.size() && r.replayed[j].k < l.k - 3) ++j;
    const ReplaySetpoint* m = nullptr;
    for (std::size_t i = j; i < r.replayed.size() && r.replayed[i].k <= l.k; ++i)
      if (r.replayed[i].counter == l.counter) m = &r.replayed[i];
    if (!m) {
      ++r.unmatched;
      continue;
    }
    ++r.compared;
    r.max_difference = std::fmax(r.max_difference, std::fabs(l.x - m->x));
    r.max_difference = std::fmax(r.max_difference, std::fabs(l.y - m->y));
  }
}

void check_stop(bool (*stop)()) {
  if (stop && stop()) throw ReplayInterrupted();
}

std::string ns_text(std::int64_t ns) {
  char b[40];
  std::snprintf(b, sizeof b, "%.6f s", static_cast<double>(ns) * 1e-9);
  return b;
}

// The clocked replay's work, bounded before it starts: no gap beyond kMaxLogGapNs, at most
// kMaxReplayTicks periods (timestamps are known to be non-decreasing).
void check_span(const std::vector<hal::TimestampedFrame>& log, std::int64_t period) {
  for (std::size_t i = 1; i < log.size(); ++i) {
    const std::int64_t gap = log[i].rx_time_ns - log[i - 1].rx_time_ns;
    if (gap > kMaxLogGapNs)
      throw BadLog("frame " + std::to_string(i + 1) + " comes " + ns_text(gap) + " after the one before it (at most " +
                   ns_text(kMaxLogGapNs) + " of silence in a replayed log)");
  }
  const std::int64_t span = log.back().rx_time_ns - log.front().rx_time_ns;
  if (span / period >= kMaxReplayTicks)
    throw BadLog("the log spans " + ns_text(span) + ", " + std::to_string(span / period) + " periods (at most " +
                 std::to_string(kMaxReplayTicks) + ")");
}

template <typename Controller>
ReplayResult run_lockstep(const HostConfig& c, const std::vector<hal::TimestampedFrame>& log, bool (*stop)()) {
  hal::FakeClock clock(0);
  LogBus bus(log, clock);
  bus.set_lockstep_limit(0);
  auto loop = std::make_unique<fw::ControlLoop<Controller>>(bus, clock, clock);
  const fw::LoopStatus ls = loop->configure(c.loop);
  if (ls != fw::LoopStatus::Ok) throw std::runtime_error(std::string("firmware refused the configuration: ") + fw::to_string(ls));
  const std::int64_t t0 = log.front().rx_time_ns;
  const std::int64_t period = loop->period_ns();
  loop->start_at(0);
  ReplayResult r;
  std::int64_t bursts = 0, n = 0;
  auto tick = [&] {
    check_stop(stop);
    clock.set(n * period);
    bus.sent().clear();
    const fw::TickReport& rep = loop->step();
    for (const hal::CanFrame& f : bus.sent()) {
      ReplaySetpoint s;
      if (!decode_setpoint(c.loop.protocol, f, s)) continue;
      s.k = bursts;
      s.t = static_cast<double>(rep.release_ns) * 1e-9;
      s.flags = rep.flags;
      r.replayed.push_back(s);
    }
    ++n;
    ++r.ticks;
  };
  std::int64_t triggers = 0;  // one tick each: bounded as the clocked replay's periods
  for (const hal::TimestampedFrame& f : log) triggers += is_trigger(c.loop.protocol, f.frame) ? 1 : 0;
  if (triggers >= kMaxReplayTicks)
    throw BadLog("the log holds " + std::to_string(triggers) + " lock-step triggers (RobotStateY frames), at most " +
                 std::to_string(kMaxReplayTicks - 1));
  tick();  // the waiting tick cmpc-fw-lockstep runs at once
  for (std::size_t i = 0; i < log.size(); ++i) {
    if (!is_trigger(c.loop.protocol, log[i].frame)) continue;
    bus.set_lockstep_limit(i + 1);
    ++bursts;
    tick();
  }
  bus.set_lockstep_limit(log.size());
  tick();  // the tick cmpc-fw runs when it is stopped, with what came after the last burst
  std::int64_t seen = 0;
  for (std::size_t i = 0; i < log.size(); ++i) {
    const hal::TimestampedFrame& f = log[i];
    if (is_trigger(c.loop.protocol, f.frame)) ++seen;
    ReplaySetpoint s;
    if (!decode_setpoint(c.loop.protocol, f.frame, s)) {
      note_undecodable(c.loop.protocol, f.frame, i, r);
      continue;
    }
    s.t = static_cast<double>(f.rx_time_ns - t0) * 1e-9;
    s.k = seen;
    r.logged.push_back(s);
  }
  match(r);
  return r;
}

template <typename Controller>
ReplayResult run_with(const HostConfig& c, const std::vector<hal::TimestampedFrame>& log, bool (*stop)()) {
  hal::FakeClock clock(0);
  LogBus bus(log, clock);
  auto loop = std::make_unique<fw::ControlLoop<Controller>>(bus, clock, clock);
  const fw::LoopStatus ls = loop->configure(c.loop);
  if (ls != fw::LoopStatus::Ok) throw std::runtime_error(std::string("firmware refused the configuration: ") + fw::to_string(ls));
  const std::int64_t t0 = log.front().rx_time_ns;
  const std::int64_t period = loop->period_ns();
  check_span(log, period);
  clock.set(t0);
  loop->start_at(t0);
  ReplayResult r;
  const std::int64_t end = log.back().rx_time_ns;
  for (std::int64_t k = 0; t0 + k * period <= end; ++k) {
    check_stop(stop);
    clock.set(t0 + k * period);
    bus.sent().clear();
    const fw::TickReport& rep = loop->step();
    for (const hal::CanFrame& f : bus.sent()) {
      ReplaySetpoint s;
      if (!decode_setpoint(c.loop.protocol, f, s)) continue;
      s.k = k;  // the scheduler's tick: the gait clock stands still while the loop does not walk
      s.t = static_cast<double>(rep.release_ns - t0) * 1e-9;
      s.flags = rep.flags;
      r.replayed.push_back(s);
    }
    ++r.ticks;
  }
  for (std::size_t i = 0; i < log.size(); ++i) {
    const hal::TimestampedFrame& f = log[i];
    ReplaySetpoint s;
    if (!decode_setpoint(c.loop.protocol, f.frame, s)) {
      note_undecodable(c.loop.protocol, f.frame, i, r);
      continue;
    }
    s.t = static_cast<double>(f.rx_time_ns - t0) * 1e-9;
    // The scheduler tick the frame was sent in, or after it when the bus delayed it.
    s.k = (f.rx_time_ns - t0) / period;
    r.logged.push_back(s);
  }
  match(r);
  return r;
}

}  // namespace

ReplayResult replay_log(const HostConfig& c, sim::ControllerKind id, const std::vector<hal::TimestampedFrame>& log,
                        bool lockstep, bool (*stop)()) {
  if (log.empty()) throw BadLog("empty log");
  std::size_t ours = 0;
  for (const hal::TimestampedFrame& f : log) {
    proto::Message m{};
    if (f.frame.flags == 0 && proto::message_for_id(c.loop.protocol, f.frame.id, m)) ++ours;
  }
  if (ours == 0) {
    char b[120];
    std::snprintf(b, sizeof b, "no frame of the log is one of the protocol's at base id 0x%03X (firmware.base_id)",
                  static_cast<unsigned>(c.loop.protocol.base_id));
    throw BadLog(b);
  }
  ReplayResult r;
  const bool built = fw::dispatch_controller<double>(id, c.sim.N, c.sim.n, [&](auto tag) {
    using Controller = typename decltype(tag)::type;
    r = lockstep ? run_lockstep<Controller>(c, log, stop) : run_with<Controller>(c, log, stop);
  });
  if (!built)
    throw std::runtime_error(std::string("replay runs the firmware's controllers: N in {") + fw::kFirmwareHorizonsText +
                             "}, C1 with n = 1 (got N = " + std::to_string(c.sim.N) + ", n = " + std::to_string(c.sim.n) + ")");
  return r;
}

void write_setpoints_csv(const std::string& path, const std::vector<ReplaySetpoint>& s) {
  tools::AtomicFile f(path);  // complete or absent, also on SIGINT
  f.write("k,t,zmp_x,zmp_y,fault_flags\n");
  for (const ReplaySetpoint& p : s)
    f.printf("%lld,%.9g,%.17g,%.17g,%u\n", static_cast<long long>(p.k), p.t, p.x, p.y, static_cast<unsigned>(p.flags));
  f.commit();
}

std::vector<hal::TimestampedFrame> read_bus_log(std::istream& in, const std::string& path) {
  can::CandumpReader reader(in);
  std::vector<hal::TimestampedFrame> frames;
  can::CandumpRecord r;
  while (reader.next(r)) {
    const std::uint64_t line = reader.counts().lines;
    if (frames.size() == kMaxLogFrames)
      throw BadLog(path + ":" + std::to_string(line) + ": more than " + std::to_string(kMaxLogFrames) + " frames");
    if (!frames.empty() && r.time_ns < frames.back().rx_time_ns)
      throw BadLog(path + ":" + std::to_string(line) + ": the timestamp goes backwards (" +
                   ns_text(r.time_ns) + " after " + ns_text(frames.back().rx_time_ns) + ")");
    hal::TimestampedFrame f;
    f.frame = r.frame;
    f.rx_time_ns = r.time_ns;
    frames.push_back(f);
  }
  if (in.bad()) throw BadLog(path + ": read error");
  if (reader.stopped())
    throw BadLog(path + ":" + std::to_string(reader.counts().lines) + ": a line longer than " +
                 std::to_string(can::kMaxLineLength) + " characters (reading stopped there)");
  if (reader.bad_lines() > 0)
    throw BadLog(path + ":" + std::to_string(reader.counts().first_bad_line) + ": not a candump -L line");
  if (frames.empty()) throw BadLog(path + ": no frames in the log");
  return frames;
}

std::vector<hal::TimestampedFrame> read_bus_log(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw BadLog(path + ": is a directory, not a log");
  std::ifstream in(path);
  if (!in) throw BadLog(path + ": cannot read the log");
  return read_bus_log(in, path);
}

}  // namespace cmpc::sil
