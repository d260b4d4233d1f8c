#include "cmpc_sil/host_config.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <utility>

#include "cmpc_fw/loop_dispatch.hpp"
#include "cmpc_fw_linux/fw_config.hpp"
#include "cmpc_sim/closed_loop.hpp"
#include "cmpc_tools/checked_number.hpp"

namespace cmpc::sil {

namespace {

// The firmware's own limits on its times (robot_config.hpp's check: at most an hour) and the
// plant node's sensor options (the accelerometer signal carries +-200 m/s^2).
constexpr std::int64_t kHourNs = 3600LL * 1000000000LL;
constexpr double kMaxNoise = 50.0;  // m/s^2 std dev
constexpr double kMaxBias = 100.0;  // m/s^2

double parse_double(const std::string& key, const std::string& v) {
  try {
    return tools::parse_real(key, v);
  } catch (const tools::NumberError& e) {
    throw sim::ConfigError(key, e.problem());
  }
}

double in_range(const std::string& key, const std::string& v, double lo, double hi) {
  try {
    return tools::checked_real(key, tools::parse_real(key, v), lo, hi);
  } catch (const tools::NumberError& e) {
    throw sim::ConfigError(key, e.problem());
  }
}

// A time key in its unit (ns_per_unit: 1e6 for _ms, 1e3 for _us), checked before it becomes ns.
std::int64_t time_ns(const std::string& key, const std::string& v, double ns_per_unit) {
  try {
    return tools::scaled_integer<std::int64_t>(key, tools::parse_real(key, v), ns_per_unit, 0, kHourNs);
  } catch (const tools::NumberError& e) {
    throw sim::ConfigError(key, e.problem());
  }
}

long long parse_int(const std::string& key, const std::string& v, long long lo, long long hi) {
  errno = 0;
  char* end = nullptr;
  const long long i = std::strtoll(v.c_str(), &end, 0);
  if (v.empty() || *end != '\0' || errno != 0)
    throw sim::ConfigError(key, "expected an integer, got '" + v + "'");
  if (i < lo || i > hi)
    throw sim::ConfigError(key, "out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]: " + v);
  return i;
}

double nonneg(const std::string& key, double d) {
  if (d < 0.0) throw sim::ConfigError(key, "must be >= 0");
  return d;
}

// The firmware.* keys of --set and the firmware's own key each one sets (what check_robot_config
// names): an error of the firmware's check names the key as the user typed it.
struct SetKey {
  const char* set_key;
  const char* fw_key;
};
constexpr SetKey kFirmwareSetKeys[] = {
    {"firmware.accel_sources", "accelerometers.count"},     {"firmware.fusion_band", "accelerometers.fusion_band"},
    {"firmware.accel_limit", "accelerometers.limit"},       {"firmware.safe_after_stale_ms", "safety.safe_after_stale_ms"},
    {"firmware.overrun_limit", "safety.overrun_limit"},     {"firmware.budget_us", "safety.budget_us"},
    {"firmware.base_id", "bus.base_id"},                    {"firmware.start_enabled", "safety.start_enabled"},
};

// The key to name for a firmware check's failure: the --set key when one of `own` set that field.
std::string typed_key(const char* fw_key, const std::vector<std::pair<std::string, std::string>>& own) {
  for (const SetKey& k : kFirmwareSetKeys)
    if (std::string(k.fw_key) == fw_key)
      for (const auto& kv : own)
        if (kv.first == k.set_key) return k.set_key;
  return fw_key;
}

}  // namespace

sim::ControllerKind firmware_controller(const sim::SimConfig& c) {
  return c.controller == sim::ControllerChoice::C2 ? sim::ControllerKind::Regular : sim::ControllerKind::Contingency;
}

fw::RobotConfig to_robot_config(const sim::SimConfig& c) {
  fw::RobotConfig r;
  r.robot.g = c.g;
  r.robot.com_height = c.l;
  r.horizon.kind = firmware_controller(c);
  r.horizon.N = c.N;
  r.horizon.n = c.n;
  r.horizon.T_c = c.T_c;
  r.horizon.tail = c.tail;
  r.horizon.w_prev = c.w_prev;
  const double end = c.run_duration() + c.T_c;
  for (int a = 0; a < 2; ++a) {
    const Axis axis = a == 0 ? Axis::X : Axis::Y;
    const AxisControllerParams<double> p = sim::axis_params(c, axis, sim::SurfaceMotion(c.scenario, axis, end));
    r.horizon.fallback_weight = p.rho_scale;
    r.bounds[a].a_min = p.bounds.a_min;
    r.bounds[a].a_max = p.bounds.a_max;
    r.bounds[a].j_min = p.bounds.j_min;
    r.bounds[a].j_max = p.bounds.j_max;
  }
  r.gait.straight_walk = c.gait;
  if (c.planner.scenario != tools::PlannerScenario::None) r.gait.source = fw::GaitSource::Planner;
  r.solver.max_iterations = c.max_iterations;
  r.solver.feasibility_tol = c.feasibility_tol;
  // The simulator's [start] is the firmware's start section (the same three policies and max_wait).
  r.start.policy = c.start.policy == sim::StartPolicy::Wait
                       ? fw::StartPolicy::Wait
                       : (c.start.policy == sim::StartPolicy::Refuse ? fw::StartPolicy::Refuse : fw::StartPolicy::None);
  r.start.max_wait = c.start.max_wait;
  // start_enabled stays false: the rigs' plant node is the supervisor (its heartbeat asks to walk).
  return r;
}

void retranslate_from_sim(HostConfig& h) {
  const fw::RobotConfig t = to_robot_config(h.sim);
  h.robot.robot = t.robot;
  h.robot.horizon = t.horizon;
  h.robot.bounds[0] = t.bounds[0];
  h.robot.bounds[1] = t.bounds[1];
  h.robot.gait = t.gait;
  h.robot.solver = t.solver;
  h.robot.start = t.start;
  h.loop = fw::to_loop_settings<double>(h.robot);
}

namespace {

// A firmware file instead of the translation: it must run the simulator's controller.
fw::RobotConfig load_fw_file(const std::string& fw_file, const sim::SimConfig& sim) {
  fw::RobotConfig r;
  const fw::host::ConfigLoad load = fw::host::load_robot_config(fw_file, {}, r);
  if (!load.ok) throw sim::ConfigError("--fw-config", load.error);
  auto differ = [&](const std::string& key, const std::string& fw_value, const std::string& sim_value) {
    throw sim::ConfigError(key, fw_value + " in " + fw_file + " but " + sim_value + " in the simulator's config");
  };
  if (r.horizon.kind != firmware_controller(sim))
    differ("controller.kind", fw::controller_name(r.horizon.kind), fw::controller_name(firmware_controller(sim)));
  const bool planner = sim.planner.scenario != tools::PlannerScenario::None;
  if ((r.gait.source == fw::GaitSource::Planner) != planner)
    differ(planner ? "planner.scenario" : "gait.source", fw::to_string(r.gait.source),
           planner ? std::string("planner scenario ") + tools::to_string(sim.planner.scenario) : std::string("no planner scenario"));
  if (r.horizon.N != sim.N) differ("horizon.N", std::to_string(r.horizon.N), std::to_string(sim.N));
  if (r.horizon.n != sim.n) differ("horizon.n", std::to_string(r.horizon.n), std::to_string(sim.n));
  if (!(r.horizon.T_c == sim.T_c)) differ("horizon.T_c", std::to_string(r.horizon.T_c), std::to_string(sim.T_c));
  return r;
}

// The planner's script from the firmware's gait (the feet it stands on before the first plan are
// that gait's), and the run's duration when none was given.
void build_planner(HostConfig& h) {
  const tools::PlannerConfig& p = h.sim.planner;
  if (p.scenario == tools::PlannerScenario::None) return;
  const GaitParams<double>& g = h.robot.gait.straight_walk;
  const bool forever = p.scenario == tools::PlannerScenario::Straight && g.plan_end == PlanEnd::Continue;
  try {
    h.planner = tools::build_script(p, g, h.sim.run_duration() + h.sim.T_c + 0.5);
  } catch (const tools::ScriptError& e) {
    throw sim::ConfigError(e.key(), e.problem());
  }
  if (h.sim.duration > 0.0 || forever) return;
  h.sim.duration = h.planner.end_s() + p.settle;
  if (!(sim::run_ticks(h.sim.duration, h.sim.dt()) <= sim::kMaxTicksPerRun))
    throw sim::ConfigError("planner.steps", "gives a run of more than " + std::to_string(static_cast<long long>(sim::kMaxTicksPerRun)) +
                                                " ticks (set run.duration)");
}

}  // namespace

HostConfig load_host_config(const std::string& file, const std::vector<std::string>& sets, const std::string& fw_file) {
  std::vector<std::string> sim_sets;
  std::vector<std::pair<std::string, std::string>> own;
  for (const std::string& s : sets) {
    if (s.rfind("firmware.", 0) == 0 || s.rfind("plant.", 0) == 0) {
      const std::size_t eq = s.find('=');
      if (eq == std::string::npos) throw sim::ConfigError(s, "expected key=value");
      own.emplace_back(s.substr(0, eq), s.substr(eq + 1));
    } else {
      sim_sets.push_back(s);
    }
  }
  HostConfig h;
  h.sim = sim::load_config(file, sim_sets);
  h.robot = fw_file.empty() ? to_robot_config(h.sim) : load_fw_file(fw_file, h.sim);
  fw::RobotConfig& R = h.robot;
  for (const auto& [key, v] : own) {
    if (!fw_file.empty() && key.rfind("firmware.", 0) == 0)
      throw sim::ConfigError(key, "set it in the firmware file " + fw_file + " (--fw-config)");
    if (key == "firmware.accel_sources") R.accelerometers.count = static_cast<std::uint8_t>(parse_int(key, v, 1, 4));
    else if (key == "firmware.fusion_band") R.accelerometers.fusion_band = nonneg(key, parse_double(key, v));
    else if (key == "firmware.accel_limit") R.accelerometers.limit = nonneg(key, parse_double(key, v));
    else if (key == "firmware.safe_after_stale_ms") R.safety.safe_after_stale_ns = time_ns(key, v, 1e6);
    else if (key == "firmware.overrun_limit") R.safety.overrun_limit = static_cast<std::uint32_t>(parse_int(key, v, 0, 1000000));
    else if (key == "firmware.budget_us") R.safety.budget_ns = time_ns(key, v, 1e3);
    else if (key == "firmware.base_id") R.bus.base_id = static_cast<std::uint16_t>(parse_int(key, v, 0, 0x7FF - proto::kMaxIdOffset));
    else if (key == "firmware.start_enabled") {
      if (v != "true" && v != "false") throw sim::ConfigError(key, "expected true or false, got '" + v + "'");
      R.safety.start_enabled = v == "true";
    } else if (key == "plant.supervisor") {
      if (v != "true" && v != "false") throw sim::ConfigError(key, "expected true or false, got '" + v + "'");
      h.plant.supervisor = v == "true";
    } else if (key == "plant.accel_count") h.plant.accel_count = static_cast<int>(parse_int(key, v, 1, 4));
    else if (key == "plant.noise") h.plant.noise = in_range(key, v, 0.0, kMaxNoise);
    else if (key.rfind("plant.bias", 0) == 0 && key.size() == 11 && key[10] >= '0' && key[10] <= '3')
      h.plant.bias[key[10] - '0'] = in_range(key, v, -kMaxBias, kMaxBias);
    else if (key == "plant.dropout") {
      h.plant.dropout = parse_double(key, v);
      if (h.plant.dropout < 0.0 || h.plant.dropout > 1.0) throw sim::ConfigError(key, "must be in [0, 1]");
    } else if (key == "plant.seed") h.plant.seed = static_cast<std::uint64_t>(parse_int(key, v, 0, 0x7FFFFFFFFFFFFFFFll));
    else throw sim::ConfigError(key, "unknown key (see --help-config)");
  }
  // A horizon this build has no controller for is a configuration error in every tool (as cmpc-fw).
  const sim::ControllerKind kind = firmware_controller(h.sim);
  if (!(kind == sim::ControllerKind::Regular || h.sim.n == fw::kFirmwareContingency))
    throw sim::ConfigError("horizon.n", "the firmware's C1 runs with n = " + std::to_string(fw::kFirmwareContingency) +
                                            " (got " + std::to_string(h.sim.n) + ")");
  if (!fw::firmware_horizon(h.sim.N))
    throw sim::ConfigError("horizon.N", std::string("the firmware is built for N in {") + fw::kFirmwareHorizonsText +
                                            "} (got " + std::to_string(h.sim.N) + ")");
  const fw::ConfigCheck check = fw::check_robot_config(R);
  if (!check.ok()) {
    const std::string key = typed_key(check.key, own);
    throw sim::ConfigError(key, std::string(check.problem) + (key == check.key ? std::string(" (the firmware's configuration)")
                                                                                 : std::string(" (the firmware's ") + check.key + ")"));
  }
  h.loop = fw::to_loop_settings<double>(R);
  build_planner(h);
  return h;
}

std::string host_keys_help() {
  return "firmware.accel_sources (int 1..4, default 1)\n"
         "firmware.fusion_band (m/s^2, default 0.05): a source farther from the others' median is excluded\n"
         "firmware.accel_limit (m/s^2, default 50): |a| above it is out of range\n"
         "firmware.safe_after_stale_ms (ms, 0..3600000, default 50): stale robot state this long enters the safe mode\n"
         "firmware.overrun_limit (int, default 3): consecutive deadline overruns that enter the safe mode\n"
         "firmware.budget_us (us, 0..3.6e9, default 0 = the period): a tick ending later overruns\n"
         "firmware.base_id (int, default 0x100): CAN identifier base\n"
         "firmware.start_enabled (true|false, default false): true takes the enable as given, without the\n"
         "  supervisor's heartbeat (bench runs only)\n"
         "plant.accel_count (int 1..4, default 1), plant.noise (m/s^2 std dev, 0..50), plant.bias0..3 (m/s^2, -100..100),\n"
         "plant.dropout (probability per sensor and period), plant.seed (int),\n"
         "plant.supervisor (true|false, default true): the plant node sends the supervisor's heartbeat\n"
         "planner.* ([planner] in the TOML, see --help-config): the planner node's scenario; with one the\n"
         "  firmware's gait comes from the planner (gait.source = planner) and the node sends it\n";
}

}  // namespace cmpc::sil
