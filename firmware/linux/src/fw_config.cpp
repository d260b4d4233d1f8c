#include "cmpc_fw_linux/fw_config.hpp"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>
#include <utility>

#include <toml++/toml.h>

namespace cmpc::fw::host {

namespace {

constexpr std::uintmax_t kMaxFileBytes = 1u << 20;  // a larger configuration file is refused
constexpr double kMaxMs = 3600.0 * 1000.0;          // every time key: at most an hour

// Problems are thrown inside this file only, as (key, problem), and become ConfigLoad.error.
struct KeyError {
  std::string key;
  std::string problem;
};

// Shortest text that reads back as the same double, kept a TOML float.
std::string format_double(double v) {
  char buf[40];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  std::string s(buf, r.ptr);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

std::string describe(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string: return "string \"" + std::string(*n.value<std::string_view>()) + "\"";
    case toml::node_type::integer: return "integer " + std::to_string(*n.value<std::int64_t>());
    case toml::node_type::floating_point: return "float " + format_double(*n.value<double>());
    case toml::node_type::boolean: return *n.value<bool>() ? "boolean true" : "boolean false";
    case toml::node_type::table: return "a table";
    case toml::node_type::array: return "an array";
    default: return "a date/time";
  }
}

// A finite number (an integer is taken as one) in [lo, hi].
double read_number(const std::string& key, const toml::node& n, double lo, double hi) {
  double v = 0.0;
  if (auto f = n.value_exact<double>()) v = *f;
  else if (auto i = n.value_exact<std::int64_t>()) v = static_cast<double>(*i);
  else throw KeyError{key, "expected a number, got " + describe(n)};
  if (!std::isfinite(v)) throw KeyError{key, "must be finite, got " + format_double(v)};
  if (v < lo || v > hi) throw KeyError{key, "must be in [" + format_double(lo) + ", " + format_double(hi) + "], got " + format_double(v)};
  return v;
}

std::int64_t read_integer(const std::string& key, const toml::node& n, std::int64_t lo, std::int64_t hi) {
  const auto i = n.value_exact<std::int64_t>();
  if (!i) throw KeyError{key, "expected an integer, got " + describe(n)};
  if (*i < lo || *i > hi) throw KeyError{key, "must be in " + std::to_string(lo) + ".." + std::to_string(hi) + ", got " + std::to_string(*i)};
  return *i;
}

// One key of the file: how to read it into the struct and how to write it back.
struct Field {
  std::string key;   // full dotted path, e.g. "bounds.x.a_min"
  std::string help;  // type, unit and meaning (the comment --print-config writes)
  std::function<void(RobotConfig&, const toml::node&)> read;
  std::function<std::string(const RobotConfig&)> write;
};

using DoubleRef = double& (*)(RobotConfig&);
// The value a reference function picks out of a const configuration.
template <typename R>
auto value_of(R ref, const RobotConfig& c) {
  RobotConfig copy = c;
  return ref(copy);
}
using NsRef = std::int64_t& (*)(RobotConfig&);
using BoolRef = bool& (*)(RobotConfig&);

Field real(std::string key, std::string help, DoubleRef ref) {
  const std::string k = key;
  return {std::move(key), std::move(help),
          [ref, k](RobotConfig& c, const toml::node& n) { ref(c) = read_number(k, n, -1e300, 1e300); },
          [ref](const RobotConfig& c) { return format_double(value_of(ref, c)); }};
}

// A time stored in ns, written in the key's unit (ns_per_unit: 1e6 for _ms, 1e3 for _us).
Field duration(std::string key, std::string help, NsRef ref, double ns_per_unit) {
  const std::string k = key;
  return {std::move(key), std::move(help),
          [ref, k, ns_per_unit](RobotConfig& c, const toml::node& n) {
            const double v = read_number(k, n, 0.0, kMaxMs * 1e6 / ns_per_unit);
            ref(c) = std::llround(v * ns_per_unit);
          },
          [ref, ns_per_unit](const RobotConfig& c) {
            return format_double(static_cast<double>(value_of(ref, c)) / ns_per_unit);
          }};
}

// An integer of type I; its range is checked before it is narrowed.
template <typename I>
Field integer(std::string key, std::string help, I& (*ref)(RobotConfig&), std::int64_t lo, std::int64_t hi) {
  const std::string k = key;
  return {std::move(key), std::move(help),
          [ref, k, lo, hi](RobotConfig& c, const toml::node& n) { ref(c) = static_cast<I>(read_integer(k, n, lo, hi)); },
          [ref](const RobotConfig& c) { return std::to_string(static_cast<std::int64_t>(value_of(ref, c))); }};
}

Field boolean(std::string key, std::string help, BoolRef ref) {
  const std::string k = key;
  return {std::move(key), std::move(help),
          [ref, k](RobotConfig& c, const toml::node& n) {
            const auto b = n.value_exact<bool>();
            if (!b) throw KeyError{k, "expected true or false, got " + describe(n)};
            ref(c) = *b;
          },
          [ref](const RobotConfig& c) { return std::string(value_of(ref, c) ? "true" : "false"); }};
}

template <typename E>
Field choice(std::string key, std::string help, E& (*ref)(RobotConfig&), std::vector<std::pair<std::string, E>> names) {
  const std::string k = key;
  return {std::move(key), std::move(help),
          [ref, k, names](RobotConfig& c, const toml::node& n) {
            std::string allowed;
            for (const auto& nv : names) allowed += (allowed.empty() ? "" : ", ") + nv.first;
            const auto s = n.value_exact<std::string>();
            if (!s) throw KeyError{k, "expected a string (one of " + allowed + "), got " + describe(n)};
            for (const auto& nv : names)
              if (*s == nv.first) {
                ref(c) = nv.second;
                return;
              }
            throw KeyError{k, "unknown value \"" + *s + "\"; expected one of " + allowed};
          },
          [ref, names](const RobotConfig& c) {
            for (const auto& nv : names)
              if (nv.second == value_of(ref, c)) return "\"" + nv.first + "\"";
            return std::string("\"?\"");
          }};
}

void add_bounds(std::vector<Field>& f, int a) {
  const std::string s = a == 0 ? "bounds.x." : "bounds.y.";
  const char* axis = a == 0 ? "x (forward)" : "y (lateral)";
  // Captureless lambdas per axis: the reference functions are plain function pointers.
  DoubleRef amin = a == 0 ? DoubleRef([](RobotConfig& c) -> double& { return c.bounds[0].a_min; })
                          : DoubleRef([](RobotConfig& c) -> double& { return c.bounds[1].a_min; });
  DoubleRef amax = a == 0 ? DoubleRef([](RobotConfig& c) -> double& { return c.bounds[0].a_max; })
                          : DoubleRef([](RobotConfig& c) -> double& { return c.bounds[1].a_max; });
  DoubleRef jmin = a == 0 ? DoubleRef([](RobotConfig& c) -> double& { return c.bounds[0].j_min; })
                          : DoubleRef([](RobotConfig& c) -> double& { return c.bounds[1].j_min; });
  DoubleRef jmax = a == 0 ? DoubleRef([](RobotConfig& c) -> double& { return c.bounds[0].j_max; })
                          : DoubleRef([](RobotConfig& c) -> double& { return c.bounds[1].j_max; });
  f.push_back(real(s + "a_min", std::string("m/s^2, REQUIRED: lowest surface acceleration on ") + axis, amin));
  f.push_back(real(s + "a_max", std::string("m/s^2, REQUIRED: highest surface acceleration on ") + axis, amax));
  f.push_back(real(s + "j_min", "m/s^3, REQUIRED, < 0: lowest jerk", jmin));
  f.push_back(real(s + "j_max", "m/s^3, REQUIRED, > 0: highest jerk", jmax));
}

// [robot], [controller], [horizon].
void add_model_fields(std::vector<Field>& f) {
  f.push_back(real("robot.g", "m/s^2: gravity", [](RobotConfig& c) -> double& { return c.robot.g; }));
  f.push_back(real("robot.com_height", "m: height of the centre of mass (pendulum length)",
                   [](RobotConfig& c) -> double& { return c.robot.com_height; }));
  f.push_back(choice<ControllerKind>("controller.kind", "c1 (contingency MPC) | c2 (regular MPC)",
                                     [](RobotConfig& c) -> ControllerKind& { return c.horizon.kind; },
                                     {{"c1", ControllerKind::Contingency}, {"c2", ControllerKind::Regular}}));
  f.push_back(integer<int>("horizon.N", "slices of the horizon (cmpc-fw is built for the values of --help)",
                           [](RobotConfig& c) -> int& { return c.horizon.N; }, 1, 100000));
  f.push_back(integer<int>("horizon.n", "C1's contingency length, 1..3",
                           [](RobotConfig& c) -> int& { return c.horizon.n; }, 1, 100));
  f.push_back(real("horizon.T_c", "s: horizon length; the loop's period is T_c / N",
                   [](RobotConfig& c) -> double& { return c.horizon.T_c; }));
  f.push_back(choice<TailMode>("horizon.tail", "hold | truncated (the paper's literal eq. 9)",
                               [](RobotConfig& c) -> TailMode& { return c.horizon.tail; },
                               {{"hold", TailMode::Hold}, {"truncated", TailMode::Truncated}}));
  f.push_back(real("horizon.w_prev", "m^-2: weight of (U[0] - z_prev)^2",
                   [](RobotConfig& c) -> double& { return c.horizon.w_prev; }));
  f.push_back(real("horizon.fallback_weight", "the soft fallback's slack weight, times the Hessian's largest diagonal",
                   [](RobotConfig& c) -> double& { return c.horizon.fallback_weight; }));
}

// [gait]: the straight walk.
void add_gait_fields(std::vector<Field>& f) {
  f.push_back(choice<GaitSource>("gait.source",
                                 "straight_walk (the paper's gait, the keys below) | planner (footstep plans over "
                                 "the bus; the keys below give the feet it stands on first and their size)",
                                 [](RobotConfig& c) -> GaitSource& { return c.gait.source; },
                                 {{"straight_walk", GaitSource::StraightWalk}, {"planner", GaitSource::Planner}}));
  f.push_back(real("gait.s_x", "m: stride", [](RobotConfig& c) -> double& { return c.gait.straight_walk.s_x; }));
  f.push_back(real("gait.s_y", "m: step width (between the feet's centres)",
                   [](RobotConfig& c) -> double& { return c.gait.straight_walk.s_y; }));
  f.push_back(real("gait.d_x", "m: foot length (ZMP box)", [](RobotConfig& c) -> double& { return c.gait.straight_walk.d_x; }));
  f.push_back(real("gait.d_y", "m: foot width (ZMP box)", [](RobotConfig& c) -> double& { return c.gait.straight_walk.d_y; }));
  f.push_back(integer<int>("gait.steps", "steps of the plan (plan_end decides what follows)",
                           [](RobotConfig& c) -> int& { return c.gait.straight_walk.steps; }, 1, 1000000));
  f.push_back(real("gait.T_ss", "s: single stance", [](RobotConfig& c) -> double& { return c.gait.straight_walk.T_ss; }));
  f.push_back(real("gait.T_ds", "s: double stance after each step", [](RobotConfig& c) -> double& { return c.gait.straight_walk.T_ds; }));
  f.push_back(real("gait.T_init", "s: initial double stance", [](RobotConfig& c) -> double& { return c.gait.straight_walk.T_init; }));
  f.push_back(choice<InitRegion>("gait.init_region", "hull | moving",
                                 [](RobotConfig& c) -> InitRegion& { return c.gait.straight_walk.init_region; },
                                 {{"hull", InitRegion::Hull}, {"moving", InitRegion::Moving}}));
  f.push_back(choice<PlanEnd>("gait.plan_end", "continue | stop",
                              [](RobotConfig& c) -> PlanEnd& { return c.gait.straight_walk.plan_end; },
                              {{"continue", PlanEnd::Continue}, {"stop", PlanEnd::Stop}}));
  f.push_back(choice<Foot>("gait.first", "right | left: the foot that swings first",
                           [](RobotConfig& c) -> Foot& { return c.gait.straight_walk.first; },
                           {{"right", Foot::Right}, {"left", Foot::Left}}));
  f.push_back(duration("gait.planner_timeout_ms",
                       "ms: with gait.source = planner, its heartbeat silent this long: the queued steps are walked, "
                       "then the robot stands (state finishing)",
                       [](RobotConfig& c) -> std::int64_t& { return c.gait.planner_timeout_ns; }, 1e6));
}

// [solver], [bus], [accelerometers].
void add_io_fields(std::vector<Field>& f) {
  f.push_back(integer<int>("solver.max_iterations", "active-set changes per solve; 0: the solver's cap",
                           [](RobotConfig& c) -> int& { return c.solver.max_iterations; }, 0, 1000000));
  f.push_back(real("solver.feasibility_tol", "m; 0: by the controller's precision (1e-11 double, 5e-6 float)",
                   [](RobotConfig& c) -> double& { return c.solver.feasibility_tol; }));
  Field base = integer<std::uint16_t>("bus.base_id", "CAN identifier base (11-bit; messages at base + offset)",
                                      [](RobotConfig& c) -> std::uint16_t& { return c.bus.base_id; }, 0, 0x7FF);
  base.write = [](const RobotConfig& c) {  // hex, as identifiers are written
    char hex[16];
    std::snprintf(hex, sizeof hex, "0x%03x", static_cast<unsigned>(c.bus.base_id));
    return std::string(hex);
  };
  f.push_back(std::move(base));
  f.push_back(integer<std::uint32_t>("bus.bitrate", "bit/s: the bus's bit rate (set on the interface: ip link)",
                                     [](RobotConfig& c) -> std::uint32_t& { return c.bus.bitrate; }, 0, 1000000000));
  f.push_back(integer<std::uint8_t>("bus.timeout_periods", "periods: a periodic message is stale after this many",
                                    [](RobotConfig& c) -> std::uint8_t& { return c.bus.timeout_periods; }, 0, 255));
  f.push_back(integer<std::uint32_t>("bus.recovery_every", "ticks between bus-off recovery attempts",
                                     [](RobotConfig& c) -> std::uint32_t& { return c.bus.recovery_every; }, 0, 1000000000));
  f.push_back(integer<std::uint32_t>("bus.counters_every", "ticks between ControllerCounters frames",
                                     [](RobotConfig& c) -> std::uint32_t& { return c.bus.counters_every; }, 0, 1000000000));
  f.push_back(integer<std::uint8_t>("accelerometers.count", "SurfaceAccel0 .. SurfaceAccel<count-1> are fused, 1..4",
                                    [](RobotConfig& c) -> std::uint8_t& { return c.accelerometers.count; }, 0, 255));
  f.push_back(real("accelerometers.fusion_band", "m/s^2: a source farther from the others' median is excluded",
                   [](RobotConfig& c) -> double& { return c.accelerometers.fusion_band; }));
  f.push_back(real("accelerometers.limit", "m/s^2: |a| above it is out of range",
                   [](RobotConfig& c) -> double& { return c.accelerometers.limit; }));
  f.push_back(duration("accelerometers.max_age_ms", "ms: an older reading is stale; 0: 1.5 periods",
                       [](RobotConfig& c) -> std::int64_t& { return c.accelerometers.max_age_ns; }, 1e6));
}

// [safety], [realtime].
void add_safety_fields(std::vector<Field>& f) {
  f.push_back(boolean("safety.start_enabled", "true: setpoints before a supervisor Enable (test rigs only)",
                      [](RobotConfig& c) -> bool& { return c.safety.start_enabled; }));
  f.push_back(duration("safety.heartbeat_timeout_ms", "ms: supervisor silent this long leaves the running state",
                       [](RobotConfig& c) -> std::int64_t& { return c.safety.heartbeat_timeout_ns; }, 1e6));
  f.push_back(duration("safety.state_max_age_ms", "ms: an older robot state is stale; 0: 1.5 periods",
                       [](RobotConfig& c) -> std::int64_t& { return c.safety.state_max_age_ns; }, 1e6));
  f.push_back(duration("safety.safe_after_stale_ms", "ms: a stale robot state this long starts the safe stop",
                       [](RobotConfig& c) -> std::int64_t& { return c.safety.safe_after_stale_ns; }, 1e6));
  f.push_back(integer<std::uint32_t>("safety.overrun_limit", "deadline overruns in a row that start the safe stop; 0: never",
                                     [](RobotConfig& c) -> std::uint32_t& { return c.safety.overrun_limit; }, 0, 1000000000));
  f.push_back(duration("safety.budget_us", "us: a tick ending later than release + budget overruns; 0: the period",
                       [](RobotConfig& c) -> std::int64_t& { return c.safety.budget_ns; }, 1e3));
  f.push_back(choice<SafeStopPolicy>("safety.safe_stop_policy", "freeze_gait | follow_plan (the old behaviour)",
                                     [](RobotConfig& c) -> SafeStopPolicy& { return c.safety.safe_stop_policy; },
                                     {{"freeze_gait", SafeStopPolicy::FreezeGait}, {"follow_plan", SafeStopPolicy::FollowPlan}}));
  f.push_back(real("safety.zmp_slew", "m/s: the most a setpoint transition moves per second",
                   [](RobotConfig& c) -> double& { return c.safety.zmp_slew; }));
  f.push_back(choice<StartPolicy>("start.policy",
                                  "none (start on the enable) | wait (extend the initial double stance by the "
                                  "certified wait, at most max_wait) | refuse (stay in standby unless tick 0 is certified)",
                                  [](RobotConfig& c) -> StartPolicy& { return c.start.policy; },
                                  {{"none", StartPolicy::None}, {"wait", StartPolicy::Wait}, {"refuse", StartPolicy::Refuse}}));
  f.push_back(real("start.max_wait", "s: the longest extra initial double stance the wait policy takes",
                   [](RobotConfig& c) -> double& { return c.start.max_wait; }));
  f.push_back(integer<int>("realtime.priority", "SCHED_FIFO priority, 1..99 (cmpc-fw --rt)",
                           [](RobotConfig& c) -> int& { return c.realtime.priority; }, -1000000, 1000000));
  f.push_back(integer<int>("realtime.cpu", "CPU to pin the loop to; -1: none",
                           [](RobotConfig& c) -> int& { return c.realtime.cpu; }, -1000000, 1000000));
  f.push_back(boolean("realtime.lock_memory", "mlockall and a prefaulted stack before the first tick (cmpc-fw --rt)",
                      [](RobotConfig& c) -> bool& { return c.realtime.lock_memory; }));
}

// Every key, in the order of the file and of --print-config.
const std::vector<Field>& fields() {
  static const std::vector<Field> all = [] {
    std::vector<Field> f;
    add_model_fields(f);
    add_bounds(f, 0);
    add_bounds(f, 1);
    add_gait_fields(f);
    add_io_fields(f);
    add_safety_fields(f);
    return f;
  }();
  return all;
}

const Field* find_field(const std::string& key) {
  for (const Field& f : fields())
    if (f.key == key) return &f;
  return nullptr;
}

// Every leaf of `t` must be a known key; tables are walked, nothing else may be an array.
void apply_table(RobotConfig& c, const toml::table& t, const std::string& prefix) {
  for (const auto& [name, node] : t) {
    const std::string key = prefix + std::string(name.str());
    if (const toml::table* sub = node.as_table()) {
      bool is_section = false;
      for (const Field& f : fields()) is_section = is_section || f.key.rfind(key + ".", 0) == 0;
      if (!is_section) throw KeyError{key, "unknown section (cmpc-fw --help-config lists the keys)"};
      apply_table(c, *sub, key + ".");
      continue;
    }
    const Field* f = find_field(key);
    if (f == nullptr) throw KeyError{key, "unknown key (cmpc-fw --help-config lists the keys)"};
    f->read(c, node);
  }
}

std::string read_file_text(const std::string& file) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status st = fs::status(file, ec);
  if (ec || !fs::exists(st)) throw KeyError{"", "cannot read the configuration file: no such file"};
  if (!fs::is_regular_file(st)) throw KeyError{"", "cannot read the configuration file: not a regular file"};
  const std::uintmax_t size = fs::file_size(file, ec);
  if (ec) throw KeyError{"", "cannot read the configuration file: " + ec.message()};
  if (size > kMaxFileBytes)
    throw KeyError{"", "configuration file of " + std::to_string(size) + " bytes; at most " + std::to_string(kMaxFileBytes)};
  std::ifstream in(file, std::ios::binary);
  if (!in) throw KeyError{"", "cannot read the configuration file: permission denied or I/O error"};
  std::string text(static_cast<std::size_t>(size), '\0');
  in.read(text.data(), static_cast<std::streamsize>(size));
  if (static_cast<std::uintmax_t>(in.gcount()) != size) throw KeyError{"", "cannot read the configuration file: short read"};
  return text;
}

// "key=value": the value as TOML if it parses as one, else a bare string.
void apply_set(RobotConfig& c, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) throw KeyError{assignment, "--set needs key=value (e.g. safety.start_enabled=true)"};
  const std::string key = assignment.substr(0, eq);
  const Field* f = find_field(key);
  if (f == nullptr) throw KeyError{key, "unknown key (cmpc-fw --help-config lists the keys)"};
  const std::string value = assignment.substr(eq + 1);
  toml::table parsed;
  try {
    parsed = toml::parse("v = " + value);
  } catch (const toml::parse_error&) {
    parsed = toml::table{};
    parsed.insert("v", value);
  }
  const toml::node* v = parsed.get("v");
  if (v == nullptr) throw KeyError{key, "--set value does not parse"};
  f->read(c, *v);
}

}  // namespace

ConfigLoad load_robot_config(const std::string& file, const std::vector<std::string>& sets, RobotConfig& out) {
  RobotConfig c{};
  std::string origin = file;
  try {
    if (!file.empty()) {
      const std::string text = read_file_text(file);
      toml::table root;
      try {
        root = toml::parse(text, file);
      } catch (const toml::parse_error& e) {
        throw KeyError{"", "TOML syntax error at line " + std::to_string(e.source().begin.line) + ": " +
                               std::string(e.description())};
      }
      apply_table(c, root, "");
    }
    origin = "--set";
    for (const std::string& s : sets) apply_set(c, s);
  } catch (const KeyError& e) {
    ConfigLoad r;
    r.error = (origin.empty() ? std::string("--set") : origin) + (e.key.empty() ? "" : ": " + e.key) + ": " + e.problem;
    return r;
  } catch (const std::exception& e) {  // out of memory, a filesystem error
    ConfigLoad r;
    r.error = (origin.empty() ? std::string("--set") : origin) + ": " + e.what();
    return r;
  }
  const ConfigCheck check = check_robot_config(c);
  if (!check.ok()) {
    ConfigLoad r;
    r.error = (file.empty() ? std::string("the configuration") : file) + ": " + check.key + ": " + check.problem;
    return r;
  }
  out = c;
  ConfigLoad r;
  r.ok = true;
  return r;
}

namespace {
std::string section_of(const std::string& key) { return key.substr(0, key.rfind('.')); }
std::string name_of(const std::string& key) { return key.substr(key.rfind('.') + 1); }

// What the loop derives from the configuration, as comment lines.
std::string derived_comments(const RobotConfig& c) {
  std::ostringstream o;
  const std::int64_t p = period_ns(c);
  char line[160];
  std::snprintf(line, sizeof line, "# period T_c / N = %.6g ms (%.6g Hz); a periodic message is stale after %d periods\n",
                static_cast<double>(p) / 1e6, p > 0 ? 1e9 / static_cast<double>(p) : 0.0, c.bus.timeout_periods);
  o << line;
  std::snprintf(line, sizeof line, "# feasibility tolerance in effect: %s m (double controller), %s m (float controller)\n",
                format_double(feasibility_tol_for<double>(c)).c_str(), format_double(feasibility_tol_for<float>(c)).c_str());
  o << line;
  const proto::ProtocolConfig pc{c.bus.base_id};
  o << "# identifiers:";
  for (const proto::MessageSpec& m : proto::kMessages) {
    const bool accel = proto::index(m.message) >= proto::index(proto::Message::SurfaceAccel0) &&
                       proto::index(m.message) < proto::index(proto::Message::SurfaceAccel0) + proto::kAccelerometerCount;
    const bool used = !accel || proto::index(m.message) - proto::index(proto::Message::SurfaceAccel0) < c.accelerometers.count;
    std::snprintf(line, sizeof line, " %s 0x%03x%s", m.name, static_cast<unsigned>(proto::can_id(pc, m.message)),
                  used ? "" : " (not fused)");
    o << line << (proto::index(m.message) + 1 == proto::kMessageCount ? "\n" : ",");
  }
  return o.str();
}
}  // namespace

std::string to_toml(const RobotConfig& c) {
  std::ostringstream o;
  o << "# The configuration cmpc-fw runs with (cmpc-fw --print-config): every key, read back exactly.\n";
  o << derived_comments(c);
  std::string section;
  for (const Field& f : fields()) {
    const std::string s = section_of(f.key);
    if (s != section) {
      o << "\n[" << s << "]\n";
      section = s;
    }
    const std::string kv = name_of(f.key) + " = " + f.write(c);
    o << kv << std::string(kv.size() < 34 ? 34 - kv.size() : 1, ' ') << "# " << f.help << "\n";
  }
  return o.str();
}

std::string keys_help() {
  const RobotConfig d{};
  std::string s;
  for (const Field& f : fields()) {
    const std::string def = f.write(d);
    s += f.key + " = " + (def == "nan" ? std::string("(no default)") : def) + "    " + f.help + "\n";
  }
  return s;
}

}  // namespace cmpc::fw::host
