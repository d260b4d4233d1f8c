// The fixed-rate control loop: what runs on the robot. Each tick at t_k = start + k dt it drains
// the bus, checks (E2E) and decodes every frame, fuses the accelerometers, runs core's controller
// on both axes and sends the ZMP setpoint and the status frame, and records its compute time.
//
// Portable to bare metal: it sees only hal::CanBus and hal::MonotonicClock, allocates nothing,
// throws nothing and names no OS. `Controller` is core's AxisControllerT (C1 or C2, any N).
//
// Degradations (each flagged in the status frame's FaultFlags):
//   no fresh surface acceleration on an axis -> C1's envelope starts at [a_min, a_max] (core's
//     surface_acc_unknown), a_k the last good value; kFaultAccelUnknown
//   no fresh robot state -> the last setpoint is held; kFaultStateStale; after
//     safe_after_stale_ns without one -> safe mode (armed once the axis's first state arrived)
//   infeasible QP -> the formulation's fallback (core); kFaultFallbackX/Y, kFaultCentreHeld
//   deadline overruns -> counted; overrun_limit in a row -> safe mode
//   bus off / down -> recover() every bus_recovery_every ticks; kFaultBusOff
//   supervisor Disable -> setpoints stop, status frames go on
// Safe mode commands the centre of the current support region on both axes and is left only by
// a supervisor ResetFaults.
// Time origin: the controllers' tick 0 (t = 0 of the gait plan) is the first tick with a robot
// state on both axes; until then the loop holds the plan's initial ZMP. In a lock-step run the
// state arrives at tick 0, so the origins coincide.
#pragma once
#include <cstdint>

#include "cmpc/axis_controller.hpp"
#include "cmpc_fw/compute_stats.hpp"
#include "cmpc_fw/int_math.hpp"
#include "cmpc_fw/fusion.hpp"
#include "cmpc_fw/scheduler.hpp"
#include "cmpc_hal/can_bus.hpp"
#include "cmpc_hal/can_protocol.hpp"
#include "cmpc_hal/protocol_filters.hpp"
#include "cmpc_hal/clock.hpp"

namespace cmpc::fw {

// Bits of the status frame's FaultFlags (16 bits on the wire).
enum FaultFlag : std::uint16_t {
  kFaultAccelUnknown = 1u << 0,     // an axis had no fresh acceleration: full-bounds envelope
  kFaultAccelExcluded = 1u << 1,    // a source was excluded this tick (stale, E2E, range, band)
  kFaultStateStale = 1u << 2,       // no fresh robot state on an axis: last setpoint held
  kFaultSafeMode = 1u << 3,         // safe mode: region centre commanded until ResetFaults
  kFaultFallbackX = 1u << 4,        // the x axis used the formulation's fallback
  kFaultFallbackY = 1u << 5,        // the y axis used the formulation's fallback
  kFaultOverrun = 1u << 6,          // the previous tick overran or periods were missed
  kFaultBusOff = 1u << 7,           // bus off or down: recovery attempted
  kFaultSendFailed = 1u << 8,       // a frame could not be sent this tick
  kFaultRxRejected = 1u << 9,       // frames failed decode / E2E this tick
  kFaultSafeByState = 1u << 10,     // latched: safe mode entered for a stale state
  kFaultSafeByOverruns = 1u << 11,  // latched: safe mode entered for overruns
  kFaultNonFinite = 1u << 12,       // core refused a measurement: last setpoint held
  kFaultDisabled = 1u << 13,        // supervisor disabled: no setpoints
  kFaultCentreHeld = 1u << 14,      // an axis's fallback failed too: box centre held
  kFaultWaiting = 1u << 15,         // no robot state yet on some axis: the walk has not started
};
constexpr std::uint16_t kFaultFallback = kFaultFallbackX | kFaultFallbackY;
constexpr std::uint16_t fallback_flag(int axis) { return axis == 0 ? kFaultFallbackX : kFaultFallbackY; }

enum class LoopStatus : std::uint8_t {
  Ok = 0,
  ControllerRefused = 1,  // core's configure() failed (controller_status() says why)
  BadPeriod = 2,          // the axes' dt differ, or dt is not a whole number of ns
  BadProtocol = 3,        // base identifier too high
  BadSettings = 4,        // accel_sources not in 1..4, a negative time, a non-finite band
};

constexpr const char* to_string(LoopStatus s) {
  switch (s) {
    case LoopStatus::Ok: return "ok";
    case LoopStatus::ControllerRefused: return "controller refused its parameters";
    case LoopStatus::BadPeriod: return "bad period (both axes need the same T_c / N)";
    case LoopStatus::BadProtocol: return "bad protocol base identifier";
    case LoopStatus::BadSettings: return "bad loop settings";
  }
  return "unknown";
}

// How the loop stops the robot when it must (the firmware configuration's safety.safe_stop_policy).
enum class SafeStopPolicy : std::uint8_t {
  FreezeGait = 0,  // the gait clock freezes at entry; the ZMP slews to the current support's centre
  FollowPlan = 1,  // the old behaviour, only on explicit request: the current region's centre
                   // while the plan clock runs on
};

struct LoopSettings {
  AxisControllerParams<double> axis[2]{};  // x, y
  GaitParams<double> gait{};
  SolverSettings<double> solver{};
  proto::ProtocolConfig protocol{};
  std::uint8_t accel_sources = 1;       // SurfaceAccel0 .. accel_sources - 1
  FusionSettings fusion{};
  std::int64_t accel_max_age_ns = 0;    // older is stale; 0: 1.5 periods
  std::int64_t safe_after_stale_ns = 50 * 1000 * 1000;  // stale state this long -> safe mode
  std::uint32_t overrun_limit = 3;      // consecutive overruns -> safe mode (0: never)
  std::int64_t budget_ns = 0;           // a tick overruns past release + budget; 0: the period
  std::uint32_t bus_recovery_every = 10;  // ticks between recover() calls while bus-off
  std::uint32_t counters_every = 10;    // ControllerCounters every this many ticks (100 ms)
  bool start_enabled = true;            // false: wait for a supervisor Enable
  // Safety settings of the firmware configuration (firmware/include/cmpc_fw/robot_config.hpp maps
  // its safety section onto these; the state machine reads them).
  std::int64_t state_max_age_ns = 0;    // a robot state older than this is stale; 0: 1.5 periods
  std::int64_t heartbeat_timeout_ns = 100 * 1000 * 1000;  // supervisor heartbeat silent this long
  SafeStopPolicy safe_stop_policy = SafeStopPolicy::FreezeGait;
  double zmp_slew_m_per_s = 0.5;        // m/s: the most a setpoint transition moves per second
  std::uint8_t timeout_periods = 3;     // a periodic message is stale after this many periods
};

struct LoopCounters {
  std::uint64_t ticks = 0;
  std::uint64_t frames_received = 0;
  std::uint64_t frames_usable = 0;
  std::uint64_t frames_rejected = 0;    // decode or E2E failed (corrupted, repeated, unknown, ...)
  std::uint64_t receive_errors = 0;
  std::uint64_t state_stale_ticks = 0;  // axis-ticks with no fresh state (setpoint held)
  std::uint64_t accel_unknown_ticks = 0;  // axis-ticks with no fresh acceleration
  std::uint64_t non_finite_ticks = 0;
  std::uint64_t fallback_ticks = 0;     // axis-ticks with a fallback outcome
  std::uint64_t centre_hold_ticks = 0;
  std::uint64_t safe_mode_entries = 0;
  std::uint64_t safe_mode_ticks = 0;
  std::uint64_t disabled_ticks = 0;
  std::uint64_t setpoints_sent = 0;
  std::uint64_t status_sent = 0;
  std::uint64_t counters_sent = 0;
  std::uint64_t send_failures = 0;
  std::uint64_t encode_failures = 0;
  std::uint64_t bus_off_ticks = 0;
  std::uint64_t recovery_attempts = 0;
  std::uint64_t recoveries = 0;
  std::uint64_t supervisor_commands = 0;
  std::uint64_t resets = 0;
};

// What the last tick did.
struct TickReport {
  std::int64_t k = 0;           // the controllers' tick (0 at the first robot state)
  std::int64_t release_ns = 0;
  std::int64_t compute_ns = 0;  // on the timing clock: drain, decode, fuse, both axes, encode, send
  double zmp[2] = {0.0, 0.0};   // commanded (sent when setpoint_sent)
  bool ran[2] = {false, false};  // the controller ticked this axis
  TickOutcome outcome[2] = {TickOutcome::HardSolved, TickOutcome::HardSolved};
  AxisMeasurement<double> measurement[2]{};
  std::uint8_t sources_used[2] = {0, 0};
  std::uint16_t flags = 0;
  proto::ControllerMode mode = proto::ControllerMode::Disabled;
  bool setpoint_sent = false;
};

namespace detail {
// The loop's settings are double (the wire and the config are); a float controller (a board with
// a single-precision FPU) gets them converted once, at configure().
template <typename T>
AxisControllerParams<T> cast(const AxisControllerParams<double>& p) {
  AxisControllerParams<T> q;
  q.model.g = static_cast<T>(p.model.g);
  q.model.l = static_cast<T>(p.model.l);
  q.horizon_time = static_cast<T>(p.horizon_time);
  q.tail = p.tail;
  q.w_prev = static_cast<T>(p.w_prev);
  q.bounds.a_min = static_cast<T>(p.bounds.a_min);
  q.bounds.a_max = static_cast<T>(p.bounds.a_max);
  q.bounds.j_min = static_cast<T>(p.bounds.j_min);
  q.bounds.j_max = static_cast<T>(p.bounds.j_max);
  q.rho_scale = static_cast<T>(p.rho_scale);
  return q;
}
template <typename T>
GaitParams<T> cast(const GaitParams<double>& g) {
  GaitParams<T> h;
  h.s_x = static_cast<T>(g.s_x);
  h.s_y = static_cast<T>(g.s_y);
  h.d_x = static_cast<T>(g.d_x);
  h.d_y = static_cast<T>(g.d_y);
  h.steps = g.steps;
  h.T_ss = static_cast<T>(g.T_ss);
  h.T_ds = static_cast<T>(g.T_ds);
  h.T_init = static_cast<T>(g.T_init);
  h.init_region = g.init_region;
  h.plan_end = g.plan_end;
  h.first = g.first;
  return h;
}
template <typename T>
SolverSettings<T> cast(const SolverSettings<double>& s) {
  SolverSettings<T> t;
  t.max_iterations = s.max_iterations;
  t.feasibility_tol = static_cast<T>(s.feasibility_tol);
  return t;
}
}  // namespace detail

// Stats: the compute-time histogram (compute_stats.hpp), a compile-time choice of storage.
template <typename Controller, typename Stats = ComputeStats>
class ControlLoop {
 public:
  static constexpr int kHorizon = Controller::kHorizon;
  using Scalar = typename Controller::Scalar;  // the controller's (double or float)

  // `clock` schedules the ticks; `timing` measures compute (the same clock on a board; a real
  // clock when `clock` is a fake one in lock-step runs). Both must outlive the loop.
  ControlLoop(hal::CanBus& bus, hal::MonotonicClock& clock, const hal::MonotonicClock& timing)
      : bus_(bus), clock_(clock), timing_(timing) {}

  [[nodiscard]] LoopStatus configure(const LoopSettings& s) {
    configured_ = false;
    if (s.accel_sources < 1 || s.accel_sources > kMaxAccelSources) return LoopStatus::BadSettings;
    if (s.accel_max_age_ns < 0 || s.safe_after_stale_ns < 0 || s.budget_ns < 0) return LoopStatus::BadSettings;
    if (!(s.fusion.band >= 0.0) || !(s.fusion.limit > 0.0)) return LoopStatus::BadSettings;
    if (!proto::valid(s.protocol)) return LoopStatus::BadProtocol;
    if (!(s.axis[0].horizon_time == s.axis[1].horizon_time)) return LoopStatus::BadPeriod;
    const double period_s = s.axis[0].horizon_time / kHorizon;
    const double period_ns = period_s * 1e9;
    if (!(period_ns >= 1.0) || !(period_ns < 1e12)) return LoopStatus::BadPeriod;
    const auto rounded = static_cast<std::int64_t>(period_ns + 0.5);
    const double err = period_ns - static_cast<double>(rounded);
    if (err > 1e-3 || err < -1e-3) return LoopStatus::BadPeriod;
    for (int a = 0; a < 2; ++a) {
      // A float controller's feasibility tolerance comes from the settings as given: set it for
      // float (about 1e-6 m), the double default would ask for what float cannot resolve.
      controller_status_ = ctrl_[a].configure(detail::cast<Scalar>(s.axis[a]), detail::cast<Scalar>(s.gait),
                                              a == 0 ? Axis::X : Axis::Y, detail::cast<Scalar>(s.solver));
      if (controller_status_ != Status::Ok) return LoopStatus::ControllerRefused;
    }
    if (!sched_.configure(rounded, s.budget_ns)) return LoopStatus::BadPeriod;
    settings_ = s;
    if (settings_.accel_max_age_ns == 0) settings_.accel_max_age_ns = rounded + rounded / 2;
    if (settings_.counters_every == 0) settings_.counters_every = 1;
    // Keeps "ticks % counters_every == 0" as a phase so that the tick divides nothing in 64 bits.
    counters_phase_ = static_cast<std::uint32_t>(divmod_u64(counters_.ticks, settings_.counters_every).remainder);
    rx_ = proto::ProtocolReceiver(s.protocol);
    configured_ = true;
    return LoopStatus::Ok;
  }

  // Tick 0 is released at the clock's now.
  void start() { start_at(clock_.now_ns()); }
  void start_at(std::int64_t t0_ns) {
    install_filters();
    rx_.reset(t0_ns);
    sched_.start(t0_ns);
    enabled_ = settings_.start_enabled;
    safe_ = false;
    latched_ = 0;
    pending_flags_ = 0;
    origin_ = -1;
    for (int a = 0; a < 2; ++a) {
      ctrl_[a].reset();
      last_cmd_[a] = static_cast<double>(ctrl_[a].previous_zmp());
      last_acc_[a] = 0.0;
      state_[a] = StateSlot{};
      state_[a].rx_ns = t0_ns;
    }
    for (AccelSlot& s : accel_) s = AccelSlot{};
  }

  // Waits for the next release and runs one tick. Returns the tick's report.
  const TickReport& step() {
    wait_release();
    run_released();
    return complete();
  }

  // step() in its three phases, for a port that sleeps or measures differently, and for tests
  // that make a tick take time on a fake clock between run_released() and complete().
  std::int64_t wait_release() {
    const std::uint64_t missed_before = sched_.counters().missed_periods;
    released_ = sched_.wait(clock_);
    if (sched_.counters().missed_periods != missed_before) pending_flags_ |= kFaultOverrun;
    return released_;
  }
  void run_released() {
    const std::int64_t t0 = timing_.now_ns();
    run_tick(released_, clock_.now_ns());
    report_.compute_ns = timing_.now_ns() - t0;
    compute_.add(report_.compute_ns);
    prev_compute_ns_ = report_.compute_ns;
  }
  const TickReport& complete() {
    if (sched_.finish(clock_.now_ns())) {
      pending_flags_ |= kFaultOverrun;
      if (settings_.overrun_limit > 0 && sched_.counters().consecutive_overruns >= settings_.overrun_limit)
        enter_safe(kFaultSafeByOverruns);
    }
    return report_;
  }

  bool configured() const { return configured_; }
  Status controller_status() const { return controller_status_; }
  const TickReport& report() const { return report_; }
  const LoopCounters& counters() const { return counters_; }
  const FusionCounters& fusion_counters(int axis) const { return fusion_counters_[axis & 1]; }
  const ScheduleCounters& schedule() const { return sched_.counters(); }
  const Stats& compute() const { return compute_; }
  const proto::ProtocolReceiver& receiver() const { return rx_; }
  const Controller& controller(int axis) const { return ctrl_[axis & 1]; }
  const AxisTickOutput<Scalar>& output(int axis) const { return out_[axis & 1]; }
  std::int64_t period_ns() const { return sched_.period_ns(); }
  bool safe_mode() const { return safe_; }
  bool enabled() const { return enabled_; }
  // The bus took the receive filters of the protocol's messages to the controller at start.
  bool filters_installed() const { return filters_installed_; }
  std::uint16_t latched_flags() const { return latched_; }

 private:
  struct StateSlot {
    double com = 0.0, com_vel = 0.0;
    std::int64_t rx_ns = 0;
    bool fresh = false;  // a usable frame since the previous tick
    bool seen = false;   // a usable frame ever
  };
  struct AccelSlot {
    double value[2] = {0.0, 0.0};
    std::int64_t rx_ns = 0;
    bool present = false;
    bool e2e_failed = false;
  };

  // Only the protocol's messages to the controller reach the loop: foreign traffic on a shared
  // bus costs no read. A bus that refuses them still delivers everything (the decoder drops what
  // is not ours), and filters_installed() says so.
  void install_filters() {
    hal::CanFilter filters[hal::CanBus::kMaxFilters];
    std::size_t n = 0;
    filters_installed_ = proto::receive_filters(settings_.protocol, proto::kControllerNode, filters,
                                                hal::CanBus::kMaxFilters, n) &&
                         bus_.set_filters(filters, n);
  }

  void enter_safe(std::uint16_t cause) {
    latched_ |= cause;
    if (!safe_) ++counters_.safe_mode_entries;
    safe_ = true;
  }

  void on_supervisor(proto::SupervisorCommand c, std::int64_t now) {
    ++counters_.supervisor_commands;
    switch (c) {
      case proto::SupervisorCommand::Enable: enabled_ = true; break;
      case proto::SupervisorCommand::Disable: enabled_ = false; break;
      case proto::SupervisorCommand::ResetFaults:
        safe_ = false;
        latched_ = 0;
        sched_.clear_consecutive();
        for (StateSlot& st : state_) st.rx_ns = now;  // the stale timer restarts
        ++counters_.resets;
        break;
    }
  }

  void drain(std::int64_t now, std::uint16_t& flags) {
    hal::TimestampedFrame f;
    // Bounded: a babbling node cannot hold the tick (the backend's queue is finite too).
    for (int budget = 0; budget < 256; ++budget) {
      const hal::ReceiveResult r = bus_.receive(f);
      if (r == hal::ReceiveResult::Empty) break;
      if (r == hal::ReceiveResult::Error) {
        ++counters_.receive_errors;
        break;
      }
      ++counters_.frames_received;
      proto::DecodedFrame d;
      const proto::RxVerdict v = rx_.receive(f, d);
      if (!v.usable()) {
        ++counters_.frames_rejected;
        flags |= kFaultRxRejected;
        // A corrupted accelerometer frame taints its source until its next good frame.
        proto::Message m;
        if (v.status == proto::DecodeStatus::CrcMismatch && proto::message_for_id(settings_.protocol, f.frame.id, m) &&
            proto::index(m) >= proto::index(proto::Message::SurfaceAccel0) &&
            proto::index(m) < proto::index(proto::Message::SurfaceAccel0) + kMaxAccelSources)
          accel_[proto::index(m) - proto::index(proto::Message::SurfaceAccel0)].e2e_failed = true;
        continue;
      }
      ++counters_.frames_usable;
      proto::RobotStateMsg st;
      proto::SurfaceAccelMsg ac;
      proto::SupervisorCommandMsg sc;
      if (proto::unpack(d, st)) {
        StateSlot& s = state_[st.axis == proto::Axis::X ? 0 : 1];
        s.com = st.com_position_m;
        s.com_vel = st.com_velocity_mps;
        s.rx_ns = f.rx_time_ns;
        s.fresh = true;
        s.seen = true;
      } else if (proto::unpack(d, ac)) {
        if (ac.sensor < kMaxAccelSources) {
          AccelSlot& s = accel_[ac.sensor];
          s.value[0] = ac.accel_x_mps2;
          s.value[1] = ac.accel_y_mps2;
          s.rx_ns = f.rx_time_ns;
          s.present = true;
          s.e2e_failed = false;
        }
      } else if (proto::unpack(d, sc)) {
        on_supervisor(sc.command, now);
      }
    }
    rx_.poll(now);
  }

  bool send(const hal::CanFrame& f, std::uint16_t& flags) {
    if (bus_.send(f) == hal::SendResult::Sent) return true;
    ++counters_.send_failures;
    flags |= kFaultSendFailed;
    return false;
  }

  void run_tick(std::int64_t k, std::int64_t now) {
    ++counters_.ticks;
    if (++counters_phase_ >= settings_.counters_every) counters_phase_ = 0;
    std::uint16_t flags = pending_flags_;
    pending_flags_ = 0;
    report_ = TickReport{};
    report_.release_ns = sched_.release_ns(k);

    // Bus health first: a bus-off controller gets its recovery attempts whatever else happens.
    const hal::BusState bs = bus_.state();
    if (bs == hal::BusState::BusOff || bs == hal::BusState::Down) {
      flags |= kFaultBusOff;
      // Every bus_recovery_every-th bus-off tick, the first one included (a countdown: no division).
      if (recovery_wait_ == 0) {
        recovery_wait_ = settings_.bus_recovery_every > 0 ? settings_.bus_recovery_every - 1 : 0;
        ++counters_.recovery_attempts;
        if (bus_.recover()) ++counters_.recoveries;
      } else {
        --recovery_wait_;
      }
      ++counters_.bus_off_ticks;
    } else {
      recovery_wait_ = 0;
    }

    drain(now, flags);

    if (origin_ < 0 && state_[0].seen && state_[1].seen) origin_ = k;
    const bool started = origin_ >= 0;
    if (!started) flags |= kFaultWaiting;
    const std::int64_t kc = started ? k - origin_ : 0;  // the controllers' tick
    report_.k = kc;
    for (int a = 0; a < 2; ++a) {
      // Fusion.
      AccelSample samples[kMaxAccelSources];
      for (std::size_t i = 0; i < settings_.accel_sources; ++i) {
        const AccelSlot& s = accel_[i];
        samples[i].present = true;  // a configured source that never spoke is stale
        samples[i].value = s.value[a];
        samples[i].fresh = s.present && now - s.rx_ns <= settings_.accel_max_age_ns;
        samples[i].e2e_failed = s.e2e_failed;
      }
      const FusionResult fr = fuse(samples, settings_.accel_sources, settings_.fusion, fusion_counters_[a]);
      if (fr.excluded > 0) flags |= kFaultAccelExcluded;
      report_.sources_used[a] = fr.used;
      AxisMeasurement<double> m;
      m.com = state_[a].com;
      m.com_vel = state_[a].com_vel;
      if (fr.ok()) {
        m.surface_acc = fr.value;
        last_acc_[a] = fr.value;
      } else {
        m.surface_acc = last_acc_[a];
        m.surface_acc_unknown = true;
        flags |= kFaultAccelUnknown;
        ++counters_.accel_unknown_ticks;
      }
      report_.measurement[a] = m;

      // Robot state and the controller.
      double cmd = last_cmd_[a];
      if (!state_[a].fresh || !started) {
        flags |= kFaultStateStale;
        ++counters_.state_stale_ticks;
        if (state_[a].seen && now - state_[a].rx_ns > settings_.safe_after_stale_ns) enter_safe(kFaultSafeByState);
      } else if (!safe_) {
        AxisTickOutput<Scalar> out;
        AxisMeasurement<Scalar> ms;
        ms.com = static_cast<Scalar>(m.com);
        ms.com_vel = static_cast<Scalar>(m.com_vel);
        ms.surface_acc = static_cast<Scalar>(m.surface_acc);
        ms.surface_acc_unknown = m.surface_acc_unknown;
        const Status st = ctrl_[a].tick(kc, ms, out);
        if (st == Status::Ok) {
          out_[a] = out;
          report_.ran[a] = true;
          report_.outcome[a] = out.outcome;
          cmd = static_cast<double>(out.zmp);
          if (out.fallback()) {
            flags |= fallback_flag(a);
            ++counters_.fallback_ticks;
          }
          if (out.outcome == TickOutcome::CentreHeld) {
            flags |= kFaultCentreHeld;
            ++counters_.centre_hold_ticks;
          }
        } else {
          flags |= kFaultNonFinite;
          ++counters_.non_finite_ticks;
        }
      }
      state_[a].fresh = false;
      if (safe_) cmd = static_cast<double>(ctrl_[a].formulation().region_centre(kc));
      last_cmd_[a] = cmd;
      report_.zmp[a] = cmd;
    }
    if (safe_) {
      flags |= kFaultSafeMode;
      ++counters_.safe_mode_ticks;
    }
    if (!enabled_) {
      flags |= kFaultDisabled;
      ++counters_.disabled_ticks;
    }
    flags |= latched_;

    hal::CanFrame f;
    if (enabled_) {
      proto::ZmpSetpointMsg sp;
      sp.x_m = report_.zmp[0];
      sp.y_m = report_.zmp[1];
      if (proto::encode(settings_.protocol, sp, tx_.take(proto::Message::ZmpSetpoint), f) == proto::EncodeStatus::Ok) {
        report_.setpoint_sent = send(f, flags);
        if (report_.setpoint_sent) ++counters_.setpoints_sent;
      } else {
        ++counters_.encode_failures;
      }
    }
    report_.flags = flags;
    report_.mode = !enabled_ ? proto::ControllerMode::Disabled
                   : safe_   ? proto::ControllerMode::Faulted
                   : (flags & ~(kFaultRxRejected | kFaultAccelExcluded)) != 0 ? proto::ControllerMode::Degraded
                                                                                : proto::ControllerMode::Enabled;
    proto::ControllerStatusMsg status;
    status.mode = report_.mode;
    status.fault_flags = flags;
    const int it0 = report_.ran[0] ? out_[0].solve.iterations : 0;
    const int it1 = report_.ran[1] ? out_[1].solve.iterations : 0;
    status.iterations = static_cast<std::uint32_t>(it0 > it1 ? it0 : it1);
    status.solve_time_us = static_cast<std::uint32_t>(last_compute_us());
    if (proto::encode(settings_.protocol, status, tx_.take(proto::Message::ControllerStatus), f) ==
        proto::EncodeStatus::Ok) {
      if (send(f, flags)) ++counters_.status_sent;
    } else {
      ++counters_.encode_failures;
    }
    if (counters_phase_ == 0) {
      proto::ControllerCountersMsg cm;
      cm.deadline_overruns = saturate32(sched_.counters().overruns);
      cm.bound_violations = saturate32(ctrl_[0].counters().bound_violations + ctrl_[1].counters().bound_violations);
      if (proto::encode(settings_.protocol, cm, tx_.take(proto::Message::ControllerCounters), f) ==
          proto::EncodeStatus::Ok) {
        if (send(f, flags)) ++counters_.counters_sent;
      } else {
        ++counters_.encode_failures;
      }
    }
    report_.flags = flags;
  }

  // The status frame carries the previous tick's compute time (this one's is not over yet).
  std::int64_t last_compute_us() const {
    // Clamped before dividing: a 32-bit division (no runtime-library call on a 32-bit target).
    const std::int64_t ns = prev_compute_ns_ < 0 ? 0 : (prev_compute_ns_ > 1000000000 ? 1000000000 : prev_compute_ns_);
    return static_cast<std::int64_t>(static_cast<std::uint32_t>(ns) / 1000u);
  }
  static std::uint32_t saturate32(std::uint64_t v) { return v > 0xFFFFFFFFu ? 0xFFFFFFFFu : static_cast<std::uint32_t>(v); }

  hal::CanBus& bus_;
  hal::MonotonicClock& clock_;
  const hal::MonotonicClock& timing_;
  LoopSettings settings_{};
  Controller ctrl_[2]{};
  AxisTickOutput<Scalar> out_[2]{};
  proto::ProtocolReceiver rx_{};
  proto::SenderCounters tx_{};
  FixedRateScheduler sched_{};
  StateSlot state_[2]{};
  AccelSlot accel_[kMaxAccelSources]{};
  double last_cmd_[2] = {0.0, 0.0};
  double last_acc_[2] = {0.0, 0.0};
  FusionCounters fusion_counters_[2]{};
  LoopCounters counters_{};
  Stats compute_{};
  TickReport report_{};
  std::int64_t prev_compute_ns_ = 0;
  std::int64_t released_ = 0;
  std::int64_t origin_ = -1;  // scheduler tick of the controllers' tick 0; -1 before any state
  std::uint32_t recovery_wait_ = 0;    // bus-off ticks until the next recover()
  std::uint32_t counters_phase_ = 0;   // counters_.ticks % settings_.counters_every
  Status controller_status_ = Status::NotConfigured;
  std::uint16_t latched_ = 0;
  std::uint16_t pending_flags_ = 0;
  bool enabled_ = false;
  bool safe_ = false;
  bool configured_ = false;
  bool filters_installed_ = false;
};

}  // namespace cmpc::fw
