// The fixed-rate control loop: what runs on the robot. Each tick at t_k = start + k dt it
//   ingest()  drains the bus, checks (E2E) and decodes every frame, fuses the accelerometers;
//   decide()  turns the tick's inputs into events, the state machine's next state
//             (loop_state.hpp, the transition table) and each axis's target setpoint (core's
//             controller while running, the held setpoint while holding, the safe stop's);
//   actuate() rate-limits the target and sends the ZMP setpoint (in the states that send one);
//   report()  sends the status (state, faults, latched causes), the counters and one
//             diagnostics page, and records its compute time.
// Worst case per tick: 256 frames drained (each O(signals)), fusion O(16), two controller ticks
// bounded by the solver's max_iterations, four sends. ros2_control's read/update/write.
//
// Portable to bare metal: it sees only hal::CanBus and hal::MonotonicClock, allocates nothing,
// throws nothing and names no OS. `Controller` is core's AxisControllerT (C1 or C2, any N).
//
// States and what each sends (proto::LoopState; the table in loop_state.hpp):
//   WaitingForState, Standby, Disabled -> status only, no setpoint
//   Running  -> core's setpoint on both axes (Finishing too: a planner's queue, the planner silent)
//   Standing -> a planner's gait with nothing queued: the balance law (safe_stop.hpp) over the
//               centre of the box inside both feet
//   Holding  -> the last setpoint, ZmpSetpoint.Hold set (a robot state older than state_max_age_ns)
//   SafeStop -> policy FreezeGait (default): the gait clock frozen at entry, the ZMP slewed to the
//               centre of the support at that instant and kept there, balancing the DCM on fresh
//               states (safe_stop.hpp), the centre held without them; ZmpSetpoint.Stop set.
//               Policy FollowPlan: the current region's centre while the plan clock runs on.
// Degradations (flagged in FaultFlags, proto/fault_flags.hpp):
//   no fresh surface acceleration on an axis -> C1's envelope starts at [a_min, a_max] (core's
//     surface_acc_unknown), a_k the last good value; accel_unknown (the walk cannot start so)
//   robot state older than state_max_age_ns -> Holding; older than safe_after_stale_ns -> SafeStop
//   heartbeat silent for heartbeat_timeout_ns while walking -> SafeStop
//   infeasible QP -> the formulation's fallback (core); fallback_x/y, centre_held
//   deadline overruns -> counted; overrun_limit in a row -> SafeStop
//   bus off / down -> recover() every bus_recovery_every ticks; bus_off
//   supervisor Disable -> Disabled: setpoints stop, status frames go on
// Every change of the setpoint's source (holding -> running, safe stop -> running after a reset,
// disabled -> running, the entry to a safe stop) and every safe-stop setpoint is rate-limited to
// zmp_slew_m_per_s; the first setpoint of a run is the controller's own (nothing to slew from).
// Start policy (settings.start_policy, start_gate.hpp): configure() computes core's start
// certificate once; refuse, or a wait past max_wait, keeps the loop in Standby (the state
// machine's C never set) and the certificate goes out on the diagnostics pages start_*; wait
// configures both controllers with the initial double stance extended by the certified wait, so
// the walk's tick 0 is feasible and the first step comes after the wait.
// Gait from a planner (settings.gait_source = Planner, contract section 12): the controllers take
// their boxes from a footstep queue instead of the configured walk. Before any plan the robot
// stands on the configured walk's feet before its step 1 (Standing: the safe stop's balance law
// brings the DCM over the centre of the box inside both feet; the controllers rest). A
// plan's frames are assembled whole (proto::PlanAssembler) and checked in the tick that completes
// them -- only in Standing, Running or Finishing, i.e. enabled on fresh inputs -- by core's re-plan
// rules and the closed form of both axes at that tick's measurement (replan_check.hpp); every
// answer, and the queue and plan clock, go out in PlanStatus each tick. At most one plan is checked
// per tick: one completed while another waits for its check replaces it. A partial plan dropped by
// the assembler is answered inconsistent. Running walks the queued steps while the planner's
// heartbeat is alive; silent for planner_timeout_ns, Finishing walks only what is queued, then the
// queue's end stands the robot (Standing): never a step the planner did not send.
// Time origin: the controllers' tick 0 (t = 0 of the gait plan) is the first running tick; the
// gait clock runs in Running, Holding, Standing and Finishing (and SafeStop under FollowPlan) and
// stands still otherwise; it is the plans' time base (PlanStatus.PlanClock). In a lock-step run the state, the accelerometers and the heartbeat arrive at tick 0,
// so the walk starts at tick 0.
#pragma once
#include <cmath>
#include <cstdint>
#include <type_traits>
#include <utility>

#include "cmpc/axis_controller.hpp"
#include "cmpc/footstep_queue.hpp"
#include "cmpc/replan_check.hpp"
#include "cmpc/straight_walk_planner.hpp"
#include "cmpc_fw/compute_stats.hpp"
#include "cmpc_fw/fusion.hpp"
#include "cmpc_fw/int_math.hpp"
#include "cmpc_fw/loop_counters.hpp"
#include "cmpc_fw/loop_settings.hpp"
#include "cmpc_fw/loop_state.hpp"
#include "cmpc_fw/safe_stop.hpp"
#include "cmpc_fw/scheduler.hpp"
#include "cmpc_fw/start_gate.hpp"
#include "cmpc_hal/can_bus.hpp"
#include "cmpc_hal/can_protocol.hpp"
#include "cmpc_hal/plan_assembler.hpp"
#include "cmpc_hal/protocol_filters.hpp"
#include "cmpc_hal/clock.hpp"
#include "cmpc_hal/fault_flags.hpp"

namespace cmpc::fw {

// The wire's fault bits (hal/protocol) under the firmware's names.
using proto::fallback_flag;
using proto::FaultFlag;
using proto::kFaultAccelExcluded;
using proto::kFaultAccelUnknown;
using proto::kFaultBusOff;
using proto::kFaultCentreHeld;
using proto::kFaultEncodeFailed;
using proto::kFaultFallback;
using proto::kFaultFallbackX;
using proto::kFaultFallbackY;
using proto::kFaultHeartbeatStale;
using proto::kFaultNonFinite;
using proto::kFaultOverrun;
using proto::kFaultPlannerStale;
using proto::kFaultPlanRefused;
using proto::kFaultRxRejected;
using proto::kFaultSendFailed;
using proto::kFaultSlewing;
using proto::kFaultStateStale;

// Stats: the compute-time histogram (compute_stats.hpp), a compile-time choice of storage.
template <typename Controller, typename Stats = ComputeStats>
class ControlLoop {
 public:
  static constexpr int kHorizon = Controller::kHorizon;
  using Scalar = typename Controller::Scalar;  // the controller's (double or float)
  using Queue = FootstepQueue<Scalar, kFootstepCapacity>;
  static_assert(kFootstepCapacity >= proto::kMaxPlanSteps, "the queue holds a whole plan");

  // `clock` schedules the ticks; `timing` measures compute (the same clock on a board; a real
  // clock when `clock` is a fake one in lock-step runs). Both must outlive the loop.
  ControlLoop(hal::CanBus& bus, hal::MonotonicClock& clock, const hal::MonotonicClock& timing)
      : bus_(bus), clock_(clock), timing_(timing) {}

  // Before start() only.
  [[nodiscard]] LoopStatus configure(const LoopSettings& s) {
    if (started_) return LoopStatus::AlreadyStarted;
    configured_ = false;
    if (!settings_valid(s)) return LoopStatus::BadSettings;
    if (!(s.axis[0].horizon_time == s.axis[1].horizon_time)) return LoopStatus::BadPeriod;
    const double period_ns = s.axis[0].horizon_time / kHorizon * 1e9;
    if (!(period_ns >= 1.0) || !(period_ns < 1e12)) return LoopStatus::BadPeriod;
    const auto rounded = static_cast<std::int64_t>(period_ns + 0.5);
    const double err = period_ns - static_cast<double>(rounded);
    if (err > 1e-3 || err < -1e-3) return LoopStatus::BadPeriod;
    // The bus's timeouts follow the loop's own period: a table for another period is refused.
    proto::ProtocolConfig pc = s.protocol;
    pc.timeout_periods = s.timeout_periods;
    if (pc.period_ns != rounded || !proto::valid(pc)) return LoopStatus::BadProtocol;
    if (!configure_controllers(s, s.gait)) return LoopStatus::ControllerRefused;
    // The start certificate (policy wait/refuse), before anything is kept: a wait reconfigures
    // the controllers with the longer initial stance.
    controller_status_ = certify_start<Formulation, Scalar, kHorizon>(s, start_);
    if (controller_status_ != Status::Ok) return LoopStatus::CertificateFailed;
    if (start_.verdict == StartVerdict::Wait) {
      GaitParams<double> g = s.gait;
      g.T_init = start_.T_init;
      if (!configure_controllers(s, g)) return LoopStatus::ControllerRefused;
    }
    start_certified_ = start_.certified(s.start_policy);
    if (!sched_.configure(rounded, s.budget_ns)) return LoopStatus::BadPeriod;
    settings_ = s;
    settings_.protocol = pc;
    if (settings_.accel_max_age_ns == 0) settings_.accel_max_age_ns = rounded + rounded / 2;
    if (settings_.state_max_age_ns == 0) settings_.state_max_age_ns = rounded + rounded / 2;
    if (settings_.heartbeat_timeout_ns == 0) settings_.heartbeat_timeout_ns = s.timeout_periods * rounded;
    if (settings_.counters_every == 0) settings_.counters_every = 1;
    omega_ = ctrl_[0].formulation().omega();
    if (!(settings_.safe_stop_gain > 0.0)) settings_.safe_stop_gain = static_cast<double>(omega_);
    slew_step_ = settings_.zmp_slew_m_per_s * static_cast<double>(rounded) * 1e-9;
    rx_.configure(pc);  // in place: a temporary receiver would sit on configure()'s stack frame
    configured_ = true;
    return LoopStatus::Ok;
  }

  // Tick 0 is released at the clock's now.
  void start() { start_at(clock_.now_ns()); }
  void start_at(std::int64_t t0_ns) {
    install_filters();
    rx_.reset(t0_ns);
    sched_.start(t0_ns);
    started_ = true;
    state_ = LoopState::WaitingForState;
    latched_ = 0;
    pending_events_ = 0;
    pending_flags_ = 0;
    counters_phase_ = 0;
    diag_page_ = 0;
    walk_started_ = false;
    gait_k_ = 0;
    last_k_ = 0;
    ever_sent_ = false;
    slewing_ = false;
    heartbeat_ = HeartbeatSlot{};
    for (int a = 0; a < 2; ++a) {
      ctrl_[a].reset();
      target_[a] = static_cast<double>(ctrl_[a].previous_zmp());
      sent_[a] = target_[a];
      last_acc_[a] = 0.0;
      state_slot_[a] = StateSlot{};
    }
    for (AccelSlot& s : accel_) s = AccelSlot{};
    start_planner();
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
  // Overruns in a row reach the state machine on the next tick.
  const TickReport& complete() {
    if (sched_.finish(clock_.now_ns())) {
      pending_flags_ |= kFaultOverrun;
      if (settings_.overrun_limit > 0 && sched_.counters().consecutive_overruns >= settings_.overrun_limit)
        pending_events_ |= kEventOverruns;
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
  const proto::ControllerReceiver& receiver() const { return rx_; }
  const Controller& controller(int axis) const { return ctrl_[axis & 1]; }
  const AxisTickOutput<Scalar>& output(int axis) const { return out_[axis & 1]; }
  const LoopSettings& settings() const { return settings_; }
  std::int64_t period_ns() const { return sched_.period_ns(); }
  LoopState state() const { return state_; }
  // The start certificate configure() computed (NotChecked under policy none).
  const StartReport& start_report() const { return start_; }
  std::uint8_t latched() const { return latched_; }
  // The support a FreezeGait safe stop brings the ZMP to (valid in SafeStop).
  const Interval<double>& stop_support(int axis) const { return stop_support_[axis & 1]; }
  // The bus took the receive filters of the protocol's messages to the controller at start.
  bool filters_installed() const { return filters_installed_; }
  // Gait from a planner: the footstep queue the controllers walk, and the last PlanStatus sent.
  const Queue& queue() const { return queue_; }
  const proto::PlanStatusMsg& plan_status() const { return plan_status_; }

 private:
  struct StateSlot {
    double com = 0.0, com_vel = 0.0;
    std::int64_t rx_ns = 0;
    bool seen = false;  // a usable frame ever
  };
  struct AccelSlot {
    double value[2] = {0.0, 0.0};
    std::int64_t rx_ns = 0;
    bool present = false;  // a usable frame ever
    bool e2e_failed = false;
  };
  struct HeartbeatSlot {
    std::int64_t rx_ns = 0;
    bool seen = false;
    bool enable = false;
  };
  struct PlannerSlot {
    std::int64_t rx_ns = 0;   // the planner's last heartbeat
    bool seen = false;
    bool plan_pending = false;  // `assembled` is whole and waits for this tick's check
    bool refused = false;       // an answer this tick was a refusal (FaultFlags.plan_refused)
    std::uint8_t partial_id = 0;  // the plan id of the frames being assembled
  };

  using Formulation = std::decay_t<decltype(std::declval<const Controller&>().formulation())>;

  bool configure_controllers(const LoopSettings& s, const GaitParams<double>& gait) {
    for (int a = 0; a < 2; ++a) {
      // A float controller's feasibility tolerance comes from the settings as given: set it for
      // float (about 1e-6 m), the double default would ask for what float cannot resolve.
      controller_status_ = ctrl_[a].configure(detail::cast<Scalar>(s.axis[a]), detail::cast<Scalar>(gait),
                                              a == 0 ? Axis::X : Axis::Y, detail::cast<Scalar>(s.solver));
      if (controller_status_ != Status::Ok) return false;
    }
    return true;
  }

  static bool settings_valid(const LoopSettings& s) {
    if (s.start_policy != StartPolicy::None && s.start_policy != StartPolicy::Wait &&
        s.start_policy != StartPolicy::Refuse)
      return false;
    if (!(s.start_max_wait_s >= 0.0) || !(s.start_max_wait_s <= 1e3)) return false;
    if (s.accel_sources < 1 || s.accel_sources > kMaxAccelSources) return false;
    if (s.accel_max_age_ns < 0 || s.safe_after_stale_ns < 0 || s.budget_ns < 0) return false;
    if (s.state_max_age_ns < 0 || s.heartbeat_timeout_ns < 0) return false;
    if (!(s.fusion.band >= 0.0) || !(s.fusion.limit > 0.0)) return false;
    if (!(s.zmp_slew_m_per_s > 0.0) || !(s.zmp_slew_m_per_s < 1e6)) return false;
    if (!(s.safe_stop_gain >= 0.0) || !(s.safe_stop_gain < 1e6)) return false;
    if (s.timeout_periods < 2 || s.timeout_periods > proto::kMaxCounterJump + 1) return false;
    if (s.gait_source != GaitSource::StraightWalk && s.gait_source != GaitSource::Planner) return false;
    if (s.gait_source == GaitSource::Planner && (s.start_policy != StartPolicy::None || s.planner_timeout_ns <= 0))
      return false;
    return s.safe_stop_policy == SafeStopPolicy::FreezeGait || s.safe_stop_policy == SafeStopPolicy::FollowPlan;
  }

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

  // ---- ingest: the bus, the frames, the accelerometers ----

  void ingest(std::int64_t now, std::uint16_t& flags) {
    bus_health(flags);
    drain(now, flags);
    fuse_accelerometers(now, flags);
  }

  // A bus-off controller gets its recovery attempts whatever else happens.
  void bus_health(std::uint16_t& flags) {
    const hal::BusState bs = bus_.state();
    if (bs != hal::BusState::BusOff && bs != hal::BusState::Down) {
      recovery_wait_ = 0;
      return;
    }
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
      // Another node's message of the table (a bus without filters): not ours, no fault -- as
      // before the receiver kept monitors for the controller's messages only.
      if (v.status == proto::DecodeStatus::NotReceived) {
        ++counters_.frames_not_ours;
        continue;
      }
      if (!v.usable()) {
        reject(f, v, flags);
        continue;
      }
      ++counters_.frames_usable;
      accept(d, f.rx_time_ns);
    }
    rx_.poll(now);
  }

  void reject(const hal::TimestampedFrame& f, const proto::RxVerdict& v, std::uint16_t& flags) {
    ++counters_.frames_rejected;
    flags |= kFaultRxRejected;
    // A corrupted accelerometer frame taints its source until its next good frame.
    proto::Message m;
    if (v.status == proto::DecodeStatus::CrcMismatch && proto::message_for_id(settings_.protocol, f.frame.id, m) &&
        proto::index(m) >= proto::index(proto::Message::SurfaceAccel0) &&
        proto::index(m) < proto::index(proto::Message::SurfaceAccel0) + kMaxAccelSources)
      accel_[proto::index(m) - proto::index(proto::Message::SurfaceAccel0)].e2e_failed = true;
  }

  void accept(const proto::DecodedFrame& d, std::int64_t rx_ns) {
    proto::RobotStateMsg st;
    proto::SurfaceAccelMsg ac;
    proto::SupervisorCommandMsg sc;
    proto::SupervisorHeartbeatMsg hb;
    if (proto::unpack(d, st)) {
      StateSlot& s = state_slot_[st.axis == proto::Axis::X ? 0 : 1];
      s.com = st.com_position_m;
      s.com_vel = st.com_velocity_mps;
      s.rx_ns = rx_ns;
      s.seen = true;
    } else if (proto::unpack(d, ac)) {
      if (ac.sensor < kMaxAccelSources) {
        AccelSlot& s = accel_[ac.sensor];
        s.value[0] = ac.accel_x_mps2;
        s.value[1] = ac.accel_y_mps2;
        s.rx_ns = rx_ns;
        s.present = true;
        s.e2e_failed = false;
      }
    } else if (proto::unpack(d, hb)) {
      ++counters_.heartbeats;
      heartbeat_.rx_ns = rx_ns;
      heartbeat_.seen = true;
      heartbeat_.enable = hb.enable_request;
    } else if (proto::unpack(d, sc)) {
      ++counters_.supervisor_commands;
      pending_events_ |= sc.command == proto::SupervisorCommand::Disable ? kEventDisable : kEventReset;
    } else if (planner_gait()) {
      accept_planner(d, rx_ns);
    }
  }

  void fuse_accelerometers(std::int64_t now, std::uint16_t& flags) {
    for (int a = 0; a < 2; ++a) {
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
      AxisMeasurement<double>& m = report_.measurement[a];
      m.com = state_slot_[a].com;
      m.com_vel = state_slot_[a].com_vel;
      accel_fresh_[a] = fr.ok();
      if (fr.ok()) {
        m.surface_acc = fr.value;
        last_acc_[a] = fr.value;
      } else {
        m.surface_acc = last_acc_[a];
        m.surface_acc_unknown = true;
        flags |= kFaultAccelUnknown;
        ++counters_.accel_unknown_ticks;
      }
    }
  }

  // ---- decide: events, the state machine, the targets ----

  std::uint16_t events(std::int64_t now, std::uint16_t& flags) {
    std::uint16_t ev = pending_events_;
    pending_events_ = 0;
    bool fresh = true, timed_out = false;
    for (const StateSlot& s : state_slot_) {
      fresh = fresh && s.seen && now - s.rx_ns <= settings_.state_max_age_ns;
      timed_out = timed_out || !s.seen || now - s.rx_ns > settings_.safe_after_stale_ns;
    }
    if (fresh) ev |= kEventStateFresh;
    else flags |= kFaultStateStale;
    if (fresh && accel_fresh_[0] && accel_fresh_[1]) ev |= kEventInputsFresh;
    if (timed_out) ev |= kEventStateTimedOut;
    const bool alive = settings_.start_enabled ||
                       (heartbeat_.seen && now - heartbeat_.rx_ns <= settings_.heartbeat_timeout_ns);
    if (!alive) {
      ev |= kEventHeartbeatLost;
      flags |= kFaultHeartbeatStale;
    }
    if (settings_.start_enabled || (alive && heartbeat_.enable)) ev |= kEventEnable;
    if (latched_ != 0) ev |= kEventLatched;
    if (start_certified_) ev |= kEventStartCertified;
    if (planner_gait()) {
      ev |= kEventPlannerGait;
      if (planner_.seen && now - planner_.rx_ns <= settings_.planner_timeout_ns) ev |= kEventPlannerAlive;
      else flags |= kFaultPlannerStale;
    }
    return ev;
  }

  void decide(std::int64_t k, std::int64_t now, std::uint16_t& flags) {
    std::uint16_t ev = events(now, flags);
    const LoopState before = state_;
    // The gait clock ran over the interval since the last tick if the walk was on then.
    if (walk_started_ && clock_runs(before)) gait_k_ += k - last_k_;
    last_k_ = k;
    Transition t = next_state(before, ev);
    if (planner_gait()) t = with_plan(before, ev, t, flags);
    if (t.clear_latched) {
      latched_ = 0;
      sched_.clear_consecutive();
      if (before == LoopState::SafeStop) ++counters_.resets;
    }
    latched_ = static_cast<std::uint8_t>(latched_ | t.latch);
    state_ = t.next;
    report_.events = ev;
    if (walking_state(state_) && !walk_started_) {
      walk_started_ = true;
      gait_k_ = 0;
    }
    if (state_ != before) on_transition(before);
    report_.k = gait_k_;
    for (int a = 0; a < 2; ++a) target_[a] = target_for(a, flags);
  }

  bool clock_runs(LoopState s) const {
    return walking_state(s) || s == LoopState::Holding ||
           (s == LoopState::SafeStop && settings_.safe_stop_policy == SafeStopPolicy::FollowPlan);
  }

  void on_transition(LoopState before) {
    if (state_ == LoopState::SafeStop) {
      ++counters_.safe_stop_entries;
      const double t = static_cast<double>(gait_k_) * static_cast<double>(sched_.period_ns()) * 1e-9;
      for (int a = 0; a < 2; ++a) {
        const Axis axis = a == 0 ? Axis::X : Axis::Y;
        stop_support_[a] = planner_gait() ? fw::stop_support(queue_, t, axis)
                                          : fw::stop_support(ctrl_[a].formulation().plan(), t, axis);
      }
    }
    // A new source of setpoints after some were sent: rate-limited until it is caught up with.
    // Between the states where core's controller is the source (Running, Finishing) and from any
    // state that sends to Holding (the setpoint stays where it is): no step to limit. Standing's
    // source is the balance law, so Standing <-> Running is limited.
    const bool mpc_before = before == LoopState::Running || before == LoopState::Finishing;
    const bool mpc_now = state_ == LoopState::Running || state_ == LoopState::Finishing;
    const bool same_source = (mpc_before && mpc_now) || (sends_setpoint(before) && state_ == LoopState::Holding);
    if (ever_sent_ && sends_setpoint(state_) && !same_source) slewing_ = true;
  }

  double target_for(int a, std::uint16_t& flags) {
    switch (state_) {
      case LoopState::Running:
      case LoopState::Finishing: return run_controller(a, flags);
      case LoopState::Standing: return standing_target(a);
      case LoopState::SafeStop: return safe_stop_target(a);
      default: return target_[a];  // held (Holding), or not sent
    }
  }

  // This tick's measurement of axis a in the controller's precision.
  AxisMeasurement<Scalar> scalar_measurement(int a) const {
    const AxisMeasurement<double>& m = report_.measurement[a];
    AxisMeasurement<Scalar> ms;
    ms.com = static_cast<Scalar>(m.com);
    ms.com_vel = static_cast<Scalar>(m.com_vel);
    ms.surface_acc = static_cast<Scalar>(m.surface_acc);
    ms.surface_acc_unknown = m.surface_acc_unknown;
    return ms;
  }

  double run_controller(int a, std::uint16_t& flags) {
    const AxisMeasurement<Scalar> ms = scalar_measurement(a);
    count_bound_violation(a, report_.measurement[a]);
    AxisTickOutput<Scalar> out;
    const Status st = planner_gait() ? ctrl_[a].tick(gait_k_, queue_, ms, out) : ctrl_[a].tick(gait_k_, ms, out);
    if (st != Status::Ok) {
      flags |= kFaultNonFinite;
      ++counters_.non_finite_ticks;
      return target_[a];
    }
    out_[a] = out;
    report_.ran[a] = true;
    report_.outcome[a] = out.outcome;
    if (out.fallback()) {
      flags |= fallback_flag(a);
      ++counters_.fallback_ticks;
    }
    if (out.outcome == TickOutcome::CentreHeld) {
      flags |= kFaultCentreHeld;
      ++counters_.centre_hold_ticks;
    }
    return static_cast<double>(out.zmp);
  }

  // A fused acceleration at the bound after the wire's quantisation (22000 x 1e-5 =
  // 0.22000000000000003) is no violation: the comparison allows the signal's resolution.
  void count_bound_violation(int a, const AxisMeasurement<double>& m) {
    if (m.surface_acc_unknown) return;
    const double res = proto::signal(proto::Message::SurfaceAccel0, 0).scale;
    const auto& b = settings_.axis[a].bounds;
    if (m.surface_acc < b.a_min - res || m.surface_acc > b.a_max + res) ++counters_.bound_violations;
  }

  // Standing with nothing queued: the safe stop's balance law (safe_stop.hpp) on the box inside both
  // feet, so the DCM and the COM settle over the support's centre (xi_dot = -k (xi - c)) and the ZMP
  // with them, the next plan starting from the most room there is. (core's cost, smallest ZMP
  // changes, would leave the DCM where the last step put it, on a stop at the box's edge.)
  double standing_target(int a) const {
    const Axis axis = a == 0 ? Axis::X : Axis::Y;
    const Interval<double> support = fw::stop_support(queue_, static_cast<double>(plan_time(gait_k_)), axis);
    const AxisMeasurement<double>& m = report_.measurement[a];
    return balance_zmp(m.com, m.com_vel, m.surface_acc, static_cast<double>(omega_), settings_.safe_stop_gain, support);
  }

  double safe_stop_target(int a) const {
    if (settings_.safe_stop_policy == SafeStopPolicy::FollowPlan && planner_gait())
      return static_cast<double>(queue_.region(plan_time(gait_k_), a == 0 ? Axis::X : Axis::Y).centre());
    if (settings_.safe_stop_policy == SafeStopPolicy::FollowPlan)
      return static_cast<double>(ctrl_[a].formulation().region_centre(gait_k_));
    if ((report_.events & kEventStateFresh) == 0) return stop_support_[a].centre();
    const AxisMeasurement<double>& m = report_.measurement[a];
    return balance_zmp(m.com, m.com_vel, m.surface_acc, static_cast<double>(omega_), settings_.safe_stop_gain,
                       stop_support_[a]);
  }

  // ---- actuate: the rate limit and the setpoint ----

  void actuate(std::uint16_t& flags) {
    report_.target[0] = target_[0];
    report_.target[1] = target_[1];
    if (!sends_setpoint(state_)) {
      report_.zmp[0] = sent_[0];
      report_.zmp[1] = sent_[1];
      return;
    }
    // A FreezeGait safe stop is rate-limited throughout; FollowPlan (the old behaviour) only until
    // it has caught up with the plan after its entry.
    const bool limit =
        slewing_ || (state_ == LoopState::SafeStop && settings_.safe_stop_policy == SafeStopPolicy::FreezeGait);
    bool caught_up = true;
    for (int a = 0; a < 2; ++a) {
      const double z = limit ? slew(sent_[a], target_[a], slew_step_) : target_[a];
      caught_up = caught_up && z == target_[a];
      report_.zmp[a] = z;
    }
    if (!caught_up) {
      flags |= kFaultSlewing;
      ++counters_.slewing_ticks;
    } else {
      slewing_ = false;
    }
    proto::ZmpSetpointMsg sp;
    sp.x_m = report_.zmp[0];
    sp.y_m = report_.zmp[1];
    sp.hold = state_ == LoopState::Holding;
    sp.stop = state_ == LoopState::SafeStop;
    report_.setpoint_sent = send(sp, proto::Message::ZmpSetpoint, flags);
    if (report_.setpoint_sent) {
      ++counters_.setpoints_sent;
      ever_sent_ = true;
    }
    // What the robot was told last (or, when the frame failed, what it will be told from).
    sent_[0] = report_.zmp[0];
    sent_[1] = report_.zmp[1];
  }

  // ---- report: status, counters, diagnostics ----

  void report(std::uint16_t& flags) {
    count_state();
    report_.state = state_;
    report_.latched = latched_;
    report_.flags = flags;  // what the status frame carries; send failures below are added after
    proto::ControllerStatusMsg status;
    status.state = state_;
    status.fault_flags = flags;
    status.latched = latched_;
    const int it0 = report_.ran[0] ? out_[0].solve.iterations : 0;
    const int it1 = report_.ran[1] ? out_[1].solve.iterations : 0;
    status.iterations = static_cast<std::uint32_t>(it0 > it1 ? it0 : it1);
    status.tick_time_us = static_cast<std::uint32_t>(last_compute_us());
    if (send(status, proto::Message::ControllerStatus, flags)) ++counters_.status_sent;
    if (counters_phase_ == 0) {
      proto::ControllerCountersMsg cm;
      cm.deadline_overruns = saturate32(sched_.counters().overruns);
      cm.bound_violations = saturate32(counters_.bound_violations);
      if (send(cm, proto::Message::ControllerCounters, flags)) ++counters_.counters_sent;
    }
    proto::ControllerDiagnosticsMsg dm;
    dm.page = static_cast<proto::DiagnosticPage>(diag_page_);
    dm.value = diagnostic(dm.page);
    if (++diag_page_ >= proto::kDiagnosticPageCount) diag_page_ = 0;
    if (send(dm, proto::Message::ControllerDiagnostics, flags)) ++counters_.diagnostics_sent;
    if (planner_gait()) send_plan_status(flags);
    report_.flags = flags;
  }

  void count_state() {
    switch (state_) {
      case LoopState::SafeStop: ++counters_.safe_stop_ticks; break;
      case LoopState::Holding: ++counters_.holding_ticks; break;
      case LoopState::Disabled: ++counters_.disabled_ticks; break;
      case LoopState::Finishing: ++counters_.finishing_ticks; break;
      default: break;
    }
    if ((report_.events & kEventStateFresh) == 0) ++counters_.state_stale_ticks;
    if ((report_.events & kEventHeartbeatLost) != 0) ++counters_.heartbeat_stale_ticks;
  }

  // The E2E counters summed over the messages the controller receives.
  template <typename Field>
  std::uint64_t e2e_sum(Field field) const {
    std::uint64_t sum = 0;
    for (const proto::MessageSpec& m : proto::kMessages)
      if (proto::received_by_controller(m.message)) sum += rx_.monitor(m.message).counters().*field;
    return sum;
  }
  template <typename Field>
  std::uint64_t fusion_sum(Field field) const {
    return fusion_counters_[0].*field + fusion_counters_[1].*field;
  }
  template <typename Field>
  std::uint64_t axis_sum(Field field) const {
    return ctrl_[0].counters().*field + ctrl_[1].counters().*field;
  }

  std::uint64_t diagnostic(proto::DiagnosticPage p) const {
    using P = proto::DiagnosticPage;
    using E = proto::E2eCounters;
    switch (p) {
      case P::Ticks: return counters_.ticks;
      case P::FramesReceived: return counters_.frames_received;
      case P::FramesRejected: return counters_.frames_rejected;
      case P::E2eCorrupted: return e2e_sum(&E::corrupted);
      case P::E2eRepeated: return e2e_sum(&E::repeated);
      case P::E2eWrongSequence: return e2e_sum(&E::wrong_sequence);
      case P::E2eLost: return e2e_sum(&E::lost);
      case P::E2eStaleEvents: return e2e_sum(&E::stale_events);
      case P::E2eRejected: return e2e_sum(&E::rejected);
      case P::FusionExcludedStale: return fusion_sum(&FusionCounters::excluded_stale);
      case P::FusionExcludedE2e: return fusion_sum(&FusionCounters::excluded_e2e);
      case P::FusionExcludedBand: return fusion_sum(&FusionCounters::excluded_band);
      case P::FusionExcludedRange: return fusion_sum(&FusionCounters::excluded_range);
      case P::DeadlineOverruns: return sched_.counters().overruns;
      case P::MissedPeriods: return sched_.counters().missed_periods;
      case P::HardSolvedTicks: return axis_sum(&AxisCounters::ticks) - counters_.fallback_ticks;
      case P::FallbackTicks: return counters_.fallback_ticks;
      case P::CentreHoldTicks: return counters_.centre_hold_ticks;
      case P::IterationCapHits: return axis_sum(&AxisCounters::iteration_cap_hits);
      case P::NonFiniteTicks: return counters_.non_finite_ticks;
      case P::SafeStopEntries: return counters_.safe_stop_entries;
      case P::StateStaleTicks: return counters_.state_stale_ticks;
      case P::BusOffTicks: return counters_.bus_off_ticks;
      case P::BusErrorFrames: return bus_.stats().error_frames;
      case P::BusRxOverflows: return bus_.stats().rx_overflows;
      case P::SendFailures: return counters_.send_failures;
      case P::EncodeFailures: return counters_.encode_failures;
      case P::StartVerdict: return static_cast<std::uint64_t>(start_.verdict);
      case P::StartWait: return static_cast<std::uint64_t>(start_.wait_s / proto::kStartWaitScale + 0.5);
      case P::StartAMaxX: return start_limit(start_.a_max_kind[0], start_.a_max[0]);
      case P::StartAMinX: return start_limit(start_.a_min_kind[0], start_.a_min[0]);
      case P::StartAMaxY: return start_limit(start_.a_max_kind[1], start_.a_max[1]);
      case P::StartAMinY: return start_limit(start_.a_min_kind[1], start_.a_min[1]);
    }
    return 0;
  }

  // A certifiable bound on its page: 1e-5 m/s^2 counts, rounded towards zero (never more than
  // certified); Unlimited and None (or not checked) as the pages' two reserved values.
  static std::uint64_t start_limit(LimitKind kind, double v) {
    std::int64_t raw = proto::kStartLimitNone;
    if (kind == LimitKind::Unlimited) raw = proto::kStartLimitUnlimited;
    if (kind == LimitKind::Limited) {
      const double counts = v / proto::kStartLimitScale;
      const double lim = static_cast<double>(proto::kStartLimitUnlimited - 1);
      raw = static_cast<std::int64_t>(counts > lim ? lim : (counts < -lim ? -lim : counts));
    }
    return proto::diagnostic_raw_of_signed(raw);
  }

  template <typename Msg>
  bool send(const Msg& msg, proto::Message m, std::uint16_t& flags) {
    hal::CanFrame f;
    if (proto::encode(settings_.protocol, msg, tx_.take(m), f) != proto::EncodeStatus::Ok) {
      ++counters_.encode_failures;
      flags |= kFaultEncodeFailed;
      return false;
    }
    if (bus_.send(f) == hal::SendResult::Sent) return true;
    ++counters_.send_failures;
    flags |= kFaultSendFailed;
    return false;
  }

  // ---- gait from a planner: plans in, the queue, PlanStatus out ----

  bool planner_gait() const { return settings_.gait_source == GaitSource::Planner; }
  // The plan clock at gait tick gk, s: the time the controllers' slice 0 sees (k dt, as core).
  Scalar plan_time(std::int64_t gk) const { return static_cast<Scalar>(gk) * ctrl_[0].formulation().dt(); }

  // Before any plan: the configured walk's feet before its step 1, the box inside both.
  void start_planner() {
    planner_ = PlannerSlot{};
    assembler_.reset();
    plan_status_ = proto::PlanStatusMsg{};
    if (!planner_gait()) return;
    FootBox<Scalar> left, right;
    straight_walk_feet(ctrl_[0].formulation().plan(), left, right);
    (void)queue_.place_feet(left, right);  // valid: configure() accepted the gait's sizes
    queue_.set_next_index(1);              // the straight walk's numbering: step 1 comes first
    queue_.set_standing_bounding_box(false);
  }

  void accept_planner(const proto::DecodedFrame& d, std::int64_t rx_ns) {
    proto::PlannerHeartbeatMsg hb;
    if (proto::unpack(d, hb)) {
      ++counters_.planner_heartbeats;
      planner_.rx_ns = rx_ns;
      planner_.seen = true;
      return;
    }
    const bool was_assembling = assembler_.active();
    const std::uint8_t partial = planner_.partial_id;
    switch (assembler_.add(d, assembled_)) {
      case proto::AssemblyStatus::NotAPlanFrame: return;
      case proto::AssemblyStatus::Complete: planner_.plan_pending = true; break;
      case proto::AssemblyStatus::Restarted:  // the partial plan before this frame's is dropped
        if (was_assembling) answer(partial, static_cast<std::uint8_t>(PlanStatus::Inconsistent));
        break;
      case proto::AssemblyStatus::Inconsistent:
        answer(static_cast<std::uint8_t>(d.raw[0]), static_cast<std::uint8_t>(PlanStatus::Inconsistent));
        break;
      case proto::AssemblyStatus::Pending: break;
    }
    planner_.partial_id = static_cast<std::uint8_t>(d.raw[0]);  // PlanId: every plan frame's first signal
  }

  void answer(std::uint8_t plan_id, std::uint8_t answer) {
    plan_status_.plan_id = plan_id;
    plan_status_.answer = answer;
    if (answer == static_cast<std::uint8_t>(PlanStatus::Accepted)) {
      ++counters_.plans_accepted;
    } else {
      ++counters_.plans_refused;
      planner_.refused = true;
    }
  }

  // The tick's plan, the queue's clock and the W event; the transition again with W (W only
  // chooses among the walking states, so the plan is checked exactly when the tick walks).
  Transition with_plan(LoopState before, std::uint16_t& ev, const Transition& t, std::uint16_t& flags) {
    const std::int64_t gk = walk_started_ ? gait_k_ : 0;  // the walk's first tick is plan time 0
    if (planner_.plan_pending) check_plan(gk, walking_state(t.next));
    queue_.advance(plan_time(gk));
    if (queue_.count() > 0) ev |= kEventStepsQueued;
    if (planner_.refused) flags |= kFaultPlanRefused;
    planner_.refused = false;
    return next_state(before, ev);
  }

  void check_plan(std::int64_t gk, bool walking) {
    planner_.plan_pending = false;
    if (!walking) {
      answer(assembled_.plan_id, proto::kPlanAnswerNotWalking);
      return;
    }
    const GaitParams<Scalar>& g = ctrl_[0].formulation().plan().gait();
    const WirePlan plan(assembled_, queue_.head_index(), g.d_x / Scalar(2), g.d_y / Scalar(2));
    const AxisMeasurement<Scalar> m[2] = {scalar_measurement(0), scalar_measurement(1)};
    Queue candidate;
    const PlanStatus st = replan_checked(queue_, candidate, plan, plan_time(gk), gk, ctrl_, m);
    answer(assembled_.plan_id, static_cast<std::uint8_t>(st));
  }

  // The wire's plan as core's queue reads a plan (FootstepPlan's members), converted step by step
  // on demand (no copy of the steps): FirstIndex (mod 65536) unwrapped to the index nearest the
  // queue's head, each foot the configured foot's box (half sizes as the straight walk's) turned by
  // its yaw (the box inside it).
  struct WirePlan {
    static constexpr int kCapacity = proto::kMaxPlanSteps;
    WirePlan(const proto::AssembledPlan& a, std::int32_t head, Scalar half_x, Scalar half_y)
        : wire(a), hx(half_x), hy(half_y) {
      const auto ahead = static_cast<std::int16_t>(static_cast<std::uint16_t>(a.first_index - static_cast<std::uint16_t>(head)));
      first_index = head + ahead;
      start_time = static_cast<Scalar>(a.start_time_s);
      count = a.count;
    }
    Footstep<Scalar> step(int i) const {
      const proto::AssembledStep& w = wire.steps[i];
      Footstep<Scalar> s;
      s.index = first_index + i;
      s.foot = w.left ? Foot::Left : Foot::Right;
      s.box = turned_foot_box<Scalar>(static_cast<Scalar>(w.x_m), static_cast<Scalar>(w.y_m), hx, hy,
                                      static_cast<Scalar>(w.yaw_rad));
      s.t_ss = static_cast<Scalar>(w.single_stance_s);
      s.t_ds = static_cast<Scalar>(w.double_stance_s);
      return s;
    }
    const proto::AssembledPlan& wire;
    Scalar hx, hy;
    std::int32_t first_index = 0;
    Scalar start_time = Scalar(0);
    int count = 0;
    bool complete = true;  // the assembler hands on whole plans only
  };

  void send_plan_status(std::uint16_t& flags) {
    const Scalar t = plan_time(gait_k_);
    plan_status_.active_step = static_cast<std::uint16_t>(queue_.head_index());  // mod 65536
    plan_status_.steps_left = static_cast<std::uint8_t>(queue_.count());
    plan_status_.walking = queue_.active_slot(t) >= 0;
    // The clock in whole ms, wrapped at the signal's 23 bits (2^23 ms = 8388.608 s).
    const double ms = static_cast<double>(gait_k_) * static_cast<double>(sched_.period_ns()) * 1e-6;
    const double wrapped = ms - 8388608.0 * std::floor(ms / 8388608.0);
    plan_status_.plan_clock_s = std::floor(wrapped + 1e-6) * 1e-3;
    if (send(plan_status_, proto::Message::PlanStatus, flags)) ++counters_.plan_status_sent;
  }

  void run_tick(std::int64_t k, std::int64_t now) {
    ++counters_.ticks;
    if (++counters_phase_ >= settings_.counters_every) counters_phase_ = 0;
    std::uint16_t flags = pending_flags_;
    pending_flags_ = 0;
    report_ = TickReport{};
    report_.release_ns = sched_.release_ns(k);
    ingest(now, flags);
    decide(k, now, flags);
    actuate(flags);
    report(flags);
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
  proto::ControllerReceiver rx_{};  // E2E monitors for the controller's 12 messages only
  proto::SenderCounters tx_{};
  FixedRateScheduler sched_{};
  StateSlot state_slot_[2]{};
  AccelSlot accel_[kMaxAccelSources]{};
  HeartbeatSlot heartbeat_{};
  PlannerSlot planner_{};
  Queue queue_{};                      // gait from a planner: the steps the controllers walk
  proto::PlanAssembler assembler_{};
  proto::AssembledPlan assembled_{};   // the last whole plan (planner_.plan_pending: unchecked)
  proto::PlanStatusMsg plan_status_{}; // the last answer, the queue and the plan clock
  Interval<double> stop_support_[2]{};
  StartReport start_{};
  double target_[2] = {0.0, 0.0};  // this tick's target (the held one while holding)
  double sent_[2] = {0.0, 0.0};    // the last setpoint sent
  double last_acc_[2] = {0.0, 0.0};
  double slew_step_ = 0.0;         // m per tick
  Scalar omega_ = Scalar(1);
  FusionCounters fusion_counters_[2]{};
  LoopCounters counters_{};
  Stats compute_{};
  TickReport report_{};
  std::int64_t prev_compute_ns_ = 0;
  std::int64_t released_ = 0;
  std::int64_t gait_k_ = 0;        // the controllers' tick
  std::int64_t last_k_ = 0;        // the scheduler's tick of the previous run_tick
  std::uint32_t recovery_wait_ = 0;    // bus-off ticks until the next recover()
  std::uint32_t counters_phase_ = 0;   // counters_.ticks % settings_.counters_every since start
  Status controller_status_ = Status::NotConfigured;
  LoopState state_ = LoopState::WaitingForState;
  std::uint16_t pending_events_ = 0;   // supervisor commands and overruns, for the next decide()
  std::uint16_t pending_flags_ = 0;
  std::uint8_t latched_ = 0;
  std::uint8_t diag_page_ = 0;
  bool accel_fresh_[2] = {false, false};
  bool walk_started_ = false;
  bool start_certified_ = false;   // the start policy lets the walk start (event C)
  bool ever_sent_ = false;
  bool slewing_ = false;
  bool started_ = false;
  bool configured_ = false;
  bool filters_installed_ = false;
};

}  // namespace cmpc::fw
