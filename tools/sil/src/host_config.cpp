#include "cmpc_sil/host_config.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>

#include "cmpc_sim/closed_loop.hpp"

namespace cmpc::sil {

namespace {

double parse_double(const std::string& key, const std::string& v) {
  errno = 0;
  char* end = nullptr;
  const double d = std::strtod(v.c_str(), &end);
  if (v.empty() || *end != '\0' || errno != 0 || !std::isfinite(d))
    throw sim::ConfigError(key, "expected a finite number, got '" + v + "'");
  return d;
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

}  // namespace

sim::ControllerKind firmware_controller(const sim::SimConfig& c) {
  return c.controller == sim::ControllerChoice::C2 ? sim::ControllerKind::Regular : sim::ControllerKind::Contingency;
}

HostConfig load_host_config(const std::string& file, const std::vector<std::string>& sets) {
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
  fw::LoopSettings& L = h.loop;
  for (const auto& [key, v] : own) {
    if (key == "firmware.accel_sources") L.accel_sources = static_cast<std::uint8_t>(parse_int(key, v, 1, 4));
    else if (key == "firmware.fusion_band") L.fusion.band = nonneg(key, parse_double(key, v));
    else if (key == "firmware.accel_limit") L.fusion.limit = nonneg(key, parse_double(key, v));
    else if (key == "firmware.safe_after_stale_ms") L.safe_after_stale_ns = static_cast<std::int64_t>(nonneg(key, parse_double(key, v)) * 1e6);
    else if (key == "firmware.overrun_limit") L.overrun_limit = static_cast<std::uint32_t>(parse_int(key, v, 0, 1000000));
    else if (key == "firmware.budget_us") L.budget_ns = static_cast<std::int64_t>(nonneg(key, parse_double(key, v)) * 1e3);
    else if (key == "firmware.base_id") L.protocol.base_id = static_cast<std::uint16_t>(parse_int(key, v, 0, 0x7FF - proto::kMaxIdOffset));
    else if (key == "firmware.start_enabled") {
      if (v != "true" && v != "false") throw sim::ConfigError(key, "expected true or false, got '" + v + "'");
      L.start_enabled = v == "true";
    } else if (key == "plant.supervisor") {
      if (v != "true" && v != "false") throw sim::ConfigError(key, "expected true or false, got '" + v + "'");
      h.plant.supervisor = v == "true";
    } else if (key == "plant.accel_count") h.plant.accel_count = static_cast<int>(parse_int(key, v, 1, 4));
    else if (key == "plant.noise") h.plant.noise = nonneg(key, parse_double(key, v));
    else if (key.rfind("plant.bias", 0) == 0 && key.size() == 11 && key[10] >= '0' && key[10] <= '3')
      h.plant.bias[key[10] - '0'] = parse_double(key, v);
    else if (key == "plant.dropout") {
      h.plant.dropout = parse_double(key, v);
      if (h.plant.dropout < 0.0 || h.plant.dropout > 1.0) throw sim::ConfigError(key, "must be in [0, 1]");
    } else if (key == "plant.seed") h.plant.seed = static_cast<std::uint64_t>(parse_int(key, v, 0, 0x7FFFFFFFFFFFFFFFll));
    else throw sim::ConfigError(key, "unknown key (see --help-config)");
  }
  const double end = h.sim.run_duration() + h.sim.T_c;
  for (int a = 0; a < 2; ++a) {
    const Axis axis = a == 0 ? Axis::X : Axis::Y;
    const sim::SurfaceMotion motion(h.sim.scenario, axis, end);
    L.axis[a] = sim::axis_params(h.sim, axis, motion);
  }
  L.gait = h.sim.gait;
  // The bus's timeouts follow the control period (the loop refuses a protocol of another period).
  L.protocol.period_ns = static_cast<std::int64_t>(std::llround(h.sim.dt() * 1e9));
  L.solver.max_iterations = h.sim.max_iterations;
  L.solver.feasibility_tol = h.sim.feasibility_tol;
  return h;
}

std::string host_keys_help() {
  return "firmware.accel_sources (int 1..4, default 1)\n"
         "firmware.fusion_band (m/s^2, default 0.05): a source farther from the others' median is excluded\n"
         "firmware.accel_limit (m/s^2, default 50): |a| above it is out of range\n"
         "firmware.safe_after_stale_ms (ms, default 50): stale robot state this long enters the safe mode\n"
         "firmware.overrun_limit (int, default 3): consecutive deadline overruns that enter the safe mode\n"
         "firmware.budget_us (us, default 0 = the period): a tick ending later overruns\n"
         "firmware.base_id (int, default 0x100): CAN identifier base\n"
         "firmware.start_enabled (true|false, default false): true takes the enable as given, without the\n"
         "  supervisor's heartbeat (bench runs only)\n"
         "plant.accel_count (int 1..4, default 1), plant.noise (m/s^2 std dev), plant.bias0..3 (m/s^2),\n"
         "plant.dropout (probability per sensor and period), plant.seed (int),\n"
         "plant.supervisor (true|false, default true): the plant node sends the supervisor's heartbeat\n";
}

}  // namespace cmpc::sil
