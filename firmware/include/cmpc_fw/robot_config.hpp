// The firmware's own configuration: one plain struct a robot integrator fills, checked by
// check_robot_config() (the first bad field, named by its key in the firmware TOML file) and turned
// into the loop's LoopSettings by to_loop_settings(). Freestanding: no heap, no exceptions, no OS,
// every function constexpr, so a bare-metal board keeps a `constexpr RobotConfig` and
// static_asserts it (firmware/baremetal/boards/<board>/board_config.hpp); on Linux cmpc-fw reads
// the same fields from a TOML file (firmware/linux/fw_config.cpp, config/robot-nao.toml).
//
// The horizon's N (and C1's n) stay template parameters of the controller: the struct names the N
// it was written for and check_robot_config_for() refuses a build with another.
//
// Disturbance bounds have NO defaults: they are the deck's (or vehicle floor's) worst case, which
// only the integrator knows (docs/integration.md, "Choosing a_min and a_max"). Until set they hold
// kUnset and the check names the missing key.
#pragma once
#include <cstdint>
#include <initializer_list>
#include <limits>

#include "cmpc/axis_controller.hpp"
#include "cmpc/solver_types.hpp"
#include "cmpc/supported_sizes.hpp"
#include "cmpc_fw/control_loop.hpp"
#include "cmpc_fw/fusion.hpp"
#include "cmpc_hal/can_protocol.hpp"

namespace cmpc::fw {

constexpr std::int64_t kNsPerMs = 1000000;

// A value the integrator must give; NaN until given.
inline constexpr double kUnset = std::numeric_limits<double>::quiet_NaN();


// The paper's model, a NAO-sized pendulum (config/paper.toml [model]).
struct RobotSection {
  double g = 9.81;            // m/s^2
  double com_height = 0.26;   // m, the pendulum length l
};

struct HorizonSection {
  ControllerKind kind = ControllerKind::Contingency;  // C1 (contingency) or C2 (regular)
  int N = 100;                // slices: must be the controller's template parameter
  int n = 1;                  // C1's contingency length (1..kMaxCoupled)
  double T_c = 1.0;           // s; the loop's period is T_c / N
  TailMode tail = TailMode::Hold;
  double w_prev = 0.0;        // weight of (U[0] - z_prev)^2, m^-2 (paper: 0)
  double fallback_weight = 1e6;  // the soft fallback's slack weight, times the Hessian's largest diagonal
};

// One axis's surface-acceleration bounds: no defaults.
struct AxisBoundsSection {
  double a_min = kUnset;      // m/s^2
  double a_max = kUnset;      // m/s^2
  double j_min = kUnset;      // m/s^3, < 0
  double j_max = kUnset;      // m/s^3, > 0
};

// Where the footsteps come from (GaitSource, loop_settings.hpp): the configured straight walk, or
// a planner's plans over the bus. With a planner the straight walk's keys still give the feet the
// robot stands on before the first plan (landing(0) and the first swing foot's start) and the
// feet's size (d_x, d_y).
struct GaitSection {
  GaitSource source = GaitSource::StraightWalk;
  GaitParams<double> straight_walk{};  // the paper's defaults (core's GaitParams)
  std::int64_t planner_timeout_ns = 300 * kNsPerMs;  // planner heartbeat silent this long -> finishing
};

struct SolverSection {
  int max_iterations = 0;        // 0: the solver's own cap
  double feasibility_tol = 0.0;  // m; 0: the controller's precision decides (feasibility_tol_for)
};

struct BusSection {
  std::uint16_t base_id = proto::kDefaultBaseId;  // identifiers base_id + offset (hal/protocol/messages.md)
  std::uint32_t bitrate = 1000000;                // bit/s: what the port (or `ip link ... bitrate`) sets
  std::uint8_t timeout_periods = 3;               // a periodic message is stale after this many periods
  std::uint32_t recovery_every = 10;              // ticks between bus-off recovery attempts
  std::uint32_t counters_every = 10;              // ticks between ControllerCounters frames
};

struct AccelerometerSection {
  std::uint8_t count = 1;        // SurfaceAccel0 .. SurfaceAccel<count - 1> are fused
  double fusion_band = 0.05;     // m/s^2: a source farther from the others' median is excluded
  double limit = 50.0;           // m/s^2: |a| above it is out of range
  std::int64_t max_age_ns = 0;   // older is stale; 0: 1.5 periods
};

struct SafetySection {
  bool start_enabled = false;    // true: setpoints before any supervisor Enable (test rigs only)
  std::int64_t heartbeat_timeout_ns = 100 * kNsPerMs;  // supervisor silent this long: leave running
  std::int64_t state_max_age_ns = 0;                   // an older robot state is stale; 0: 1.5 periods
  std::int64_t safe_after_stale_ns = 50 * kNsPerMs;    // stale state this long: safe stop
  std::uint32_t overrun_limit = 3;                     // deadline overruns in a row: safe stop (0: never)
  std::int64_t budget_ns = 0;                          // a tick overruns past release + budget; 0: the period
  SafeStopPolicy safe_stop_policy = SafeStopPolicy::FreezeGait;
  double zmp_slew = 0.5;                               // m/s: the most a setpoint transition moves
};

// What the loop does when tick 0 cannot carry the bounds with the gait's initial stance (core's
// start certificate, docs/formulation.md section 11; docs/integration.md, "The start policy").
struct StartSection {
  StartPolicy policy = StartPolicy::None;  // none (default), wait or refuse
  double max_wait = 1.0;                   // s: the longest extra initial double stance `wait` takes
};

// Linux only (cmpc-fw); a bare-metal board ignores it.
struct RealtimeSection {
  int priority = 50;          // SCHED_FIFO priority, 1..99 (ros2_control's default)
  int cpu = -1;               // pin to this CPU; -1: no pinning
  bool lock_memory = true;    // mlockall and a prefaulted stack before the first tick
};

struct RobotConfig {
  RobotSection robot{};
  HorizonSection horizon{};
  AxisBoundsSection bounds[2]{};  // x, y
  GaitSection gait{};
  SolverSection solver{};
  BusSection bus{};
  AccelerometerSection accelerometers{};
  SafetySection safety{};
  StartSection start{};
  RealtimeSection realtime{};
};

// The first bad field: `key` is its name in the TOML file ("bounds.x.a_min"), `problem` says why.
struct ConfigCheck {
  const char* key = nullptr;
  const char* problem = nullptr;
  constexpr bool ok() const { return key == nullptr; }
};

namespace detail {
constexpr bool finite(double v) {
  return v == v && v <= std::numeric_limits<double>::max() && v >= -std::numeric_limits<double>::max();
}
constexpr ConfigCheck bad(const char* key, const char* problem) { return ConfigCheck{key, problem}; }
constexpr ConfigCheck fine() { return ConfigCheck{}; }
// A required number in [lo, hi]; missing (kUnset) is its own problem.
constexpr ConfigCheck need(const char* key, double v, double lo, double hi, const char* range) {
  if (v != v) return bad(key, "missing: no default, the integrator must set it");
  if (!finite(v) || v < lo || v > hi) return bad(key, range);
  return fine();
}
constexpr ConfigCheck first_bad(std::initializer_list<ConfigCheck> checks) {
  for (const ConfigCheck& c : checks)
    if (!c.ok()) return c;
  return fine();
}
// The TOML keys of an axis's bounds, indexed [axis][field].
inline constexpr const char* kBoundKeys[2][4] = {
    {"bounds.x.a_min", "bounds.x.a_max", "bounds.x.j_min", "bounds.x.j_max"},
    {"bounds.y.a_min", "bounds.y.a_max", "bounds.y.j_min", "bounds.y.j_max"}};
constexpr double kBig = 1e9;  // "any finite value" in the range texts below

constexpr ConfigCheck check_model(const RobotConfig& c) {
  const HorizonSection& h = c.horizon;
  return first_bad({
      need("robot.g", c.robot.g, 1e-3, 1e3, "must be in (0, 1000] m/s^2"),
      need("robot.com_height", c.robot.com_height, 1e-4, 100.0, "must be in (0, 100] m"),
      h.kind == ControllerKind::Contingency || h.kind == ControllerKind::Regular
          ? fine() : bad("controller.kind", "must be c1 or c2"),
      h.N >= 1 && h.N <= 100000 ? fine() : bad("horizon.N", "must be in 1..100000"),
      h.n >= 1 && h.n <= kMaxCoupled ? fine() : bad("horizon.n", "must be in 1..3 (core's contingency lengths)"),
      need("horizon.T_c", h.T_c, 1e-6, 1e3, "must be in (0, 1000] s"),
      h.tail == TailMode::Hold || h.tail == TailMode::Truncated ? fine() : bad("horizon.tail", "must be hold or truncated"),
      need("horizon.w_prev", h.w_prev, 0.0, kBig, "must be a finite number >= 0"),
      need("horizon.fallback_weight", h.fallback_weight, 1e-300, kBig, "must be a finite number > 0"),
  });
}

constexpr ConfigCheck check_bounds(const AxisBoundsSection& b, int axis) {
  const char* const* k = kBoundKeys[axis];
  const ConfigCheck each = first_bad({
      need(k[0], b.a_min, -kBig, kBig, "must be a finite number, m/s^2"),
      need(k[1], b.a_max, -kBig, kBig, "must be a finite number, m/s^2"),
      need(k[2], b.j_min, -kBig, -1e-300, "must be a finite number < 0, m/s^3"),
      need(k[3], b.j_max, 1e-300, kBig, "must be a finite number > 0, m/s^3"),
  });
  if (!each.ok()) return each;
  return b.a_min <= b.a_max ? fine() : bad(k[1], "must be >= a_min");
}

constexpr ConfigCheck check_gait(const GaitSection& g) {
  const GaitParams<double>& w = g.straight_walk;
  return first_bad({
      g.source == GaitSource::StraightWalk || g.source == GaitSource::Planner
          ? fine() : bad("gait.source", "must be straight_walk or planner"),
      g.planner_timeout_ns >= 10 * kNsPerMs && g.planner_timeout_ns <= 3600 * 1000 * kNsPerMs
          ? fine() : bad("gait.planner_timeout_ms", "must be in [10, 3600000] ms"),
      need("gait.s_x", w.s_x, -kBig, kBig, "must be a finite number, m"),
      need("gait.s_y", w.s_y, 0.0, kBig, "must be a finite number >= 0, m"),
      need("gait.d_x", w.d_x, 1e-300, kBig, "must be a finite number > 0, m"),
      need("gait.d_y", w.d_y, 1e-300, kBig, "must be a finite number > 0, m"),
      w.steps >= 1 && w.steps <= 1000000 ? fine() : bad("gait.steps", "must be in 1..1000000"),
      need("gait.T_ss", w.T_ss, 1e-300, kBig, "must be a finite number > 0, s"),
      need("gait.T_ds", w.T_ds, 0.0, kBig, "must be a finite number >= 0, s"),
      need("gait.T_init", w.T_init, 0.0, kBig, "must be a finite number >= 0, s"),
      w.init_region == InitRegion::Hull || w.init_region == InitRegion::Moving
          ? fine() : bad("gait.init_region", "must be hull or moving"),
      w.plan_end == PlanEnd::Continue || w.plan_end == PlanEnd::Stop ? fine() : bad("gait.plan_end", "must be continue or stop"),
      w.first == Foot::Right || w.first == Foot::Left ? fine() : bad("gait.first", "must be right or left"),
  });
}

constexpr ConfigCheck check_io(const RobotConfig& c) {
  const BusSection& b = c.bus;
  const AccelerometerSection& a = c.accelerometers;
  return first_bad({
      c.solver.max_iterations >= 0 && c.solver.max_iterations <= 1000000
          ? fine() : bad("solver.max_iterations", "must be in 0..1000000 (0: the solver's cap)"),
      need("solver.feasibility_tol", c.solver.feasibility_tol, 0.0, 1.0, "must be in [0, 1] m (0: by precision)"),
      proto::valid(proto::ProtocolConfig{b.base_id}) ? fine() : bad("bus.base_id", "must be 0..0x7d6 (base + 0x29 stays 11-bit)"),
      b.bitrate >= 10000 && b.bitrate <= 1000000 ? fine() : bad("bus.bitrate", "must be in 10000..1000000 bit/s (classic CAN)"),
      b.timeout_periods >= 2 && b.timeout_periods <= proto::kMaxCounterJump + 1
          ? fine() : bad("bus.timeout_periods", "must be in 2..8 periods (a longer loss reads as a wrong sequence)"),
      b.recovery_every >= 1 && b.recovery_every <= 1000000 ? fine() : bad("bus.recovery_every", "must be in 1..1000000 ticks"),
      b.counters_every >= 1 && b.counters_every <= 1000000 ? fine() : bad("bus.counters_every", "must be in 1..1000000 ticks"),
      a.count >= 1 && a.count <= kMaxAccelSources ? fine() : bad("accelerometers.count", "must be in 1..4"),
      need("accelerometers.fusion_band", a.fusion_band, 0.0, kBig, "must be a finite number >= 0, m/s^2"),
      need("accelerometers.limit", a.limit, 1e-300, kBig, "must be a finite number > 0, m/s^2"),
      a.max_age_ns >= 0 && a.max_age_ns <= 3600 * 1000 * kNsPerMs ? fine() : bad("accelerometers.max_age_ms", "must be in [0, 3600000] ms"),
  });
}

constexpr ConfigCheck check_safety(const RobotConfig& c) {
  const SafetySection& s = c.safety;
  constexpr std::int64_t kHour = 3600 * 1000 * kNsPerMs;
  return first_bad({
      s.heartbeat_timeout_ns > 0 && s.heartbeat_timeout_ns <= kHour ? fine() : bad("safety.heartbeat_timeout_ms", "must be in (0, 3600000] ms"),
      s.state_max_age_ns >= 0 && s.state_max_age_ns <= kHour ? fine() : bad("safety.state_max_age_ms", "must be in [0, 3600000] ms"),
      s.safe_after_stale_ns >= 0 && s.safe_after_stale_ns <= kHour ? fine() : bad("safety.safe_after_stale_ms", "must be in [0, 3600000] ms"),
      s.overrun_limit <= 1000000 ? fine() : bad("safety.overrun_limit", "must be in 0..1000000"),
      s.budget_ns >= 0 && s.budget_ns <= kHour ? fine() : bad("safety.budget_us", "must be in [0, 3.6e9] us"),
      s.safe_stop_policy == SafeStopPolicy::FreezeGait || s.safe_stop_policy == SafeStopPolicy::FollowPlan
          ? fine() : bad("safety.safe_stop_policy", "must be freeze_gait or follow_plan"),
      need("safety.zmp_slew", s.zmp_slew, 1e-6, 1e3, "must be in [1e-6, 1000] m/s"),
      c.start.policy == StartPolicy::None || c.start.policy == StartPolicy::Wait || c.start.policy == StartPolicy::Refuse
          ? fine() : bad("start.policy", "must be none, wait or refuse"),
      need("start.max_wait", c.start.max_wait, 0.0, 1e3, "must be in [0, 1000] s"),
      c.start.policy == StartPolicy::None || c.gait.source != GaitSource::Planner
          ? fine() : bad("start.policy", "must be none with gait.source = planner (the certificate is the configured "
                                         "walk's; a planner's plans are checked one by one as they arrive)"),
      c.realtime.priority >= 1 && c.realtime.priority <= 99 ? fine() : bad("realtime.priority", "must be in 1..99"),
      c.realtime.cpu >= -1 && c.realtime.cpu <= 1023 ? fine() : bad("realtime.cpu", "must be -1 (none) or 0..1023"),
  });
}
}  // namespace detail

// Every field in range, the bounds given; the first bad field otherwise.
constexpr ConfigCheck check_robot_config(const RobotConfig& c) {
  return detail::first_bad({detail::check_model(c), detail::check_bounds(c.bounds[0], 0),
                            detail::check_bounds(c.bounds[1], 1), detail::check_gait(c.gait), detail::check_io(c),
                            detail::check_safety(c)});
}

// The loop's period T_c / N in whole nanoseconds; 0 when it is not a whole number of ns.
constexpr std::int64_t period_ns(const RobotConfig& c) {
  if (c.horizon.N < 1 || !(c.horizon.T_c > 0.0) || !(c.horizon.T_c <= 1e3)) return 0;
  const double ns = c.horizon.T_c * 1e9 / c.horizon.N;
  const auto rounded = static_cast<std::int64_t>(ns + 0.5);
  const double err = ns - static_cast<double>(rounded);
  return rounded >= 1 && err <= 1e-3 && err >= -1e-3 ? rounded : 0;
}

// check_robot_config, and the build's controller: its kind, its N (and C1's n), a whole-ns period.
constexpr ConfigCheck check_robot_config_for(const RobotConfig& c, ControllerKind kind, int N, int n) {
  const ConfigCheck all = check_robot_config(c);
  if (!all.ok()) return all;
  if (c.horizon.kind != kind) return detail::bad("controller.kind", "is not the controller this firmware is built with");
  if (c.horizon.N != N) return detail::bad("horizon.N", "is not the horizon this firmware is built with");
  if (kind == ControllerKind::Contingency && c.horizon.n != n)
    return detail::bad("horizon.n", "is not the contingency length this firmware is built with");
  if (period_ns(c) == 0) return detail::bad("horizon.T_c", "T_c / N must be a whole number of nanoseconds");
  return detail::fine();
}

// The feasibility tolerance a controller in `Scalar` runs with: the configured one, or (0) core's
// default for that precision (1e-11 m in double, 5e-6 m in float: solver_types.hpp says why).
template <typename Scalar>
constexpr double feasibility_tol_for(const RobotConfig& c) {
  return c.solver.feasibility_tol > 0.0 ? c.solver.feasibility_tol : static_cast<double>(default_feasibility_tol<Scalar>());
}

// The loop's settings for a controller in `Scalar` (double or float). Call after the check.
template <typename Scalar>
constexpr LoopSettings to_loop_settings(const RobotConfig& c) {
  LoopSettings s{};
  for (int a = 0; a < 2; ++a) {
    AxisControllerParams<double>& p = s.axis[a];
    p.model.g = c.robot.g;
    p.model.l = c.robot.com_height;
    p.horizon_time = c.horizon.T_c;
    p.tail = c.horizon.tail;
    p.w_prev = c.horizon.w_prev;
    p.rho_scale = c.horizon.fallback_weight;
    p.bounds.a_min = c.bounds[a].a_min;
    p.bounds.a_max = c.bounds[a].a_max;
    p.bounds.j_min = c.bounds[a].j_min;
    p.bounds.j_max = c.bounds[a].j_max;
  }
  s.gait = c.gait.straight_walk;
  s.gait_source = c.gait.source;
  s.planner_timeout_ns = c.gait.planner_timeout_ns;
  s.solver.max_iterations = c.solver.max_iterations;
  s.solver.feasibility_tol = feasibility_tol_for<Scalar>(c);
  s.protocol.base_id = c.bus.base_id;
  s.protocol.period_ns = period_ns(c);  // the bus's timeouts follow the loop's period
  s.timeout_periods = c.bus.timeout_periods;
  s.bus_recovery_every = c.bus.recovery_every;
  s.counters_every = c.bus.counters_every;
  s.accel_sources = c.accelerometers.count;
  s.fusion.band = c.accelerometers.fusion_band;
  s.fusion.limit = c.accelerometers.limit;
  s.accel_max_age_ns = c.accelerometers.max_age_ns;
  s.start_enabled = c.safety.start_enabled;
  s.heartbeat_timeout_ns = c.safety.heartbeat_timeout_ns;
  s.state_max_age_ns = c.safety.state_max_age_ns;
  s.safe_after_stale_ns = c.safety.safe_after_stale_ns;
  s.overrun_limit = c.safety.overrun_limit;
  s.budget_ns = c.safety.budget_ns;
  s.safe_stop_policy = c.safety.safe_stop_policy;
  s.zmp_slew_m_per_s = c.safety.zmp_slew;
  s.start_policy = c.start.policy;
  s.start_max_wait_s = c.start.max_wait;
  return s;
}

// The names the TOML file and --print-config use.
constexpr const char* to_string(SafeStopPolicy p) { return p == SafeStopPolicy::FollowPlan ? "follow_plan" : "freeze_gait"; }
constexpr const char* controller_name(ControllerKind k) { return k == ControllerKind::Regular ? "c2" : "c1"; }

}  // namespace cmpc::fw
