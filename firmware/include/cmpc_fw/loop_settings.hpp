// The loop's settings (what a robot integrator fills; firmware/include/cmpc_fw/robot_config.hpp
// maps the firmware configuration onto them) and configure()'s verdict.
#pragma once
#include <cstdint>

#include "cmpc/axis_controller.hpp"
#include "cmpc_fw/fusion.hpp"
#include "cmpc_hal/can_protocol.hpp"

namespace cmpc::fw {

enum class LoopStatus : std::uint8_t {
  Ok = 0,
  ControllerRefused = 1,  // core's configure() failed (controller_status() says why)
  BadPeriod = 2,          // the axes' dt differ, or dt is not a whole number of ns
  BadProtocol = 3,        // base identifier too high, or protocol.period_ns is not the loop's period
  BadSettings = 4,        // accel_sources not in 1..4, a negative time, a non-finite band or slew,
                          // timeout_periods outside 2..8, a start policy
                          // or max_wait out of range, a gait source or planner timeout out of
                          // range, or a start policy other than none with a planner
  AlreadyStarted = 5,     // configure() after start(): configure first, then start
  CertificateFailed = 6,  // the start policy asks for core's start certificate and core refused
                          // the parameters it certifies (controller_status() says why)
};

constexpr const char* to_string(LoopStatus s) {
  switch (s) {
    case LoopStatus::Ok: return "ok";
    case LoopStatus::ControllerRefused: return "controller refused its parameters";
    case LoopStatus::BadPeriod: return "bad period (both axes need the same T_c / N)";
    case LoopStatus::BadProtocol: return "bad protocol configuration (base identifier, or a period other than the loop's)";
    case LoopStatus::BadSettings: return "bad loop settings";
    case LoopStatus::AlreadyStarted: return "configure() after start()";
    case LoopStatus::CertificateFailed: return "the start certificate could not be computed";
  }
  return "unknown";
}

// How the loop stops the robot when it must (the firmware configuration's safety.safe_stop_policy).
enum class SafeStopPolicy : std::uint8_t {
  FreezeGait = 0,  // the gait clock freezes at entry; the ZMP slews to the current support's centre
  FollowPlan = 1,  // the old behaviour, only on explicit request: the current region's centre
                   // while the plan clock runs on
};

// What the loop does when core's start certificate (core/include/cmpc/start_certificate.hpp,
// docs/formulation.md section 11) says tick 0 cannot carry the bounds with the configured initial
// double stance (the firmware configuration's start.policy).
enum class StartPolicy : std::uint8_t {
  None = 0,    // start on the enable whatever tick 0 can carry (the default: every result as before)
  Wait = 1,    // start with the initial double stance extended by the certified wait (<= max_wait)
  Refuse = 2,  // start only when tick 0 is certified with the configured stance; else stay in Standby
};
constexpr const char* to_string(StartPolicy p) {
  return p == StartPolicy::Wait ? "wait" : (p == StartPolicy::Refuse ? "refuse" : "none");
}

// Where the footsteps come from (the firmware configuration's gait.source).
enum class GaitSource : std::uint8_t {
  StraightWalk = 0,  // the configured straight walk (contract section 5), fixed at configure()
  Planner = 1,       // a planner's plans over the bus (section 12): standing until the first
};
constexpr const char* to_string(GaitSource s) { return s == GaitSource::Planner ? "planner" : "straight_walk"; }

struct LoopSettings {
  AxisControllerParams<double> axis[2]{};  // x, y
  GaitParams<double> gait{};
  SolverSettings<double> solver{};
  proto::ProtocolConfig protocol{};     // its period_ns must be the loop's (T_c / N); its
                                        // timeout_periods is replaced by timeout_periods below
  std::uint8_t accel_sources = 1;       // SurfaceAccel0 .. accel_sources - 1
  FusionSettings fusion{};
  std::int64_t accel_max_age_ns = 0;    // older is stale; 0: 1.5 periods
  std::int64_t safe_after_stale_ns = 50 * 1000 * 1000;  // stale state this long -> safe stop
  std::uint32_t overrun_limit = 3;      // consecutive overruns -> safe stop (0: never)
  std::int64_t budget_ns = 0;           // a tick overruns past release + budget; 0: the period
  std::uint32_t bus_recovery_every = 10;  // ticks between recover() calls while bus-off
  std::uint32_t counters_every = 10;    // ControllerCounters every this many ticks (100 ms)
  // true: no supervisor on this bus -- the enable is taken as requested and the heartbeat as
  // alive (bench runs only); false: the supervisor's heartbeat handshake (loop_state.hpp).
  bool start_enabled = false;
  // Safety settings of the firmware configuration (firmware/include/cmpc_fw/robot_config.hpp maps
  // its safety section onto these; the state machine reads them).
  std::int64_t state_max_age_ns = 0;    // a robot state older than this is stale; 0: 1.5 periods
  std::int64_t heartbeat_timeout_ns = 100 * 1000 * 1000;  // supervisor heartbeat silent this long
                                        // -> safe stop; 0: timeout_periods periods
  SafeStopPolicy safe_stop_policy = SafeStopPolicy::FreezeGait;
  double zmp_slew_m_per_s = 0.5;        // m/s: the most a setpoint transition moves per second
  std::uint8_t timeout_periods = 3;     // a periodic message is stale after this many periods
  double safe_stop_gain = 0.0;          // 1/s: the safe stop's DCM gain k (safe_stop.hpp); 0: omega
  StartPolicy start_policy = StartPolicy::None;
  double start_max_wait_s = 1.0;        // s: the longest extra initial double stance `wait` takes
  GaitSource gait_source = GaitSource::StraightWalk;
  std::int64_t planner_timeout_ns = 300 * 1000 * 1000;  // planner heartbeat silent this long ->
                                        // Finishing (the queued steps, then Standing)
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

}  // namespace cmpc::fw
