#include "cmpc_sim/sim_config.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>

#include <toml++/toml.h>

#include "cmpc_tools/text.hpp"

namespace cmpc::sim {

namespace {
std::string format_count(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, v < 1e7 ? "%.0f" : "%.3g", v);
  return buf;
}
}  // namespace

int checked_grid_count(double start, double step, double max, const std::string& step_key) {
  const double count = std::floor((max - start) / step + 1e-9) + 1.0;
  if (!(count >= 1.0)) throw ConfigError(step_key, "gives an empty grid (start above max)");
  if (!(count <= kMaxGridCount))
    throw ConfigError(step_key, "gives a grid of " + format_count(count) + " values; at most " +
                                    format_count(kMaxGridCount) + " (raise the step or lower the range)");
  return static_cast<int>(count);
}

double run_ticks(double duration, double dt) { return std::round(duration / dt); }

double SimConfig::run_duration() const {
  if (duration > 0.0) return duration;
  return gait.T_init + gait.steps * (gait.T_ss + gait.T_ds);
}

namespace {

// Shortest text that reads back as the same double, kept a TOML float.
std::string format_double(double v) {
  std::string s = cmpc::tools::format_shortest(v);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

std::string describe_node(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::string: return "string \"" + std::string(*node.value<std::string_view>()) + "\"";
    case toml::node_type::integer: return "integer " + std::to_string(*node.value<std::int64_t>());
    case toml::node_type::floating_point: return "float " + format_double(*node.value<double>());
    case toml::node_type::boolean: return *node.value<bool>() ? "boolean true" : "boolean false";
    case toml::node_type::table: return "a table";
    case toml::node_type::array: return "an array";
    default: return "a date/time";
  }
}

// Checks return an empty string when the value is acceptable, else what is wrong with it.
using DoubleCheck = std::string (*)(double);
using IntCheck = std::string (*)(std::int64_t);

std::string positive(double v) { return v > 0.0 ? "" : "must be > 0"; }
std::string non_negative(double v) { return v >= 0.0 ? "" : "must be >= 0"; }
std::string negative(double v) { return v < 0.0 ? "" : "must be < 0"; }
std::string any_value(double) { return ""; }
// The [planner] keys' ranges (tools/common planner_config.hpp's PlannerLimits).
using PL = tools::PlannerLimits;
std::string within(double v, double lo, double hi) {
  return v >= lo && v <= hi ? "" : "must be in [" + tools::format_shortest(lo) + ", " + tools::format_shortest(hi) + "]";
}
std::string planner_radius(double v) { return within(v, PL::kRadiusMin, PL::kRadiusMax); }
std::string planner_angle(double v) { return within(v, -PL::kAngleMax, PL::kAngleMax); }
std::string planner_side(double v) { return within(v, -PL::kSideStepMax, PL::kSideStepMax); }
std::string planner_pause(double v) { return within(v, 0.0, PL::kPauseMax); }
std::string planner_lead(double v) { return within(v, PL::kLeadMin, PL::kLeadMax); }
std::string planner_event(double v) { return within(v, 0.0, PL::kEventMax); }
std::string planner_stride(double v) { return within(v, -PL::kStrideMax, PL::kStrideMax); }
std::string planner_offset(double v) { return within(v, PL::kOffsetMin, PL::kOffsetMax); }
std::string planner_settle(double v) { return within(v, 0.0, PL::kSettleMax); }
std::vector<std::pair<std::string, tools::PlannerScenario>> planner_names() {
  std::vector<std::pair<std::string, tools::PlannerScenario>> v;
  for (const auto& n : tools::kPlannerScenarioNames) v.emplace_back(n.name, n.value);
  return v;
}

std::string supported_horizon(std::int64_t v) {
  for (int N : kSupportedHorizons)
    if (v == N) return "";
  return "unsupported horizon; this build supports N in {" + supported_horizons_text() +
         "} (template instantiations, see tools/sim/README.md)";
}
std::string supported_coupling(std::int64_t v) {
  return v >= 1 && v <= kMaxCoupled ? "" : "unsupported contingency length; n must be in 1.." + std::to_string(kMaxCoupled);
}

// Integer keys carry their range: a value outside it is refused, never narrowed.
struct IntRange {
  std::int64_t lo;
  std::int64_t hi;
};
std::string in_range(std::int64_t v, IntRange r) {
  if (v >= r.lo && v <= r.hi) return "";
  return "must be in " + std::to_string(r.lo) + ".." + std::to_string(r.hi);
}
struct Field {
  std::string type_name;  // for messages and --help-config
  std::function<void(SimConfig&, const toml::node&, const std::string& key)> apply;
};

[[noreturn]] void wrong_type(const std::string& key, const std::string& expected, const toml::node& n) {
  throw ConfigError(key, "expected " + expected + ", got " + describe_node(n));
}

double read_double(const std::string& key, const toml::node& n, DoubleCheck check) {
  double v = 0.0;
  if (auto f = n.value_exact<double>()) {
    v = *f;
  } else if (auto i = n.value_exact<std::int64_t>()) {
    v = static_cast<double>(*i);
  } else {
    wrong_type(key, "a number", n);
  }
  if (!std::isfinite(v)) throw ConfigError(key, "must be finite, got " + format_double(v));
  const std::string problem = check(v);
  if (!problem.empty()) throw ConfigError(key, problem + ", got " + format_double(v));
  return v;
}

std::int64_t read_int(const std::string& key, const toml::node& n, IntCheck check, IntRange range) {
  const auto i = n.value_exact<std::int64_t>();
  if (!i) wrong_type(key, "an integer", n);
  std::string problem = in_range(*i, range);
  if (problem.empty() && check) problem = check(*i);
  if (!problem.empty()) throw ConfigError(key, problem + ", got " + std::to_string(*i));
  return *i;
}

template <typename E>
E read_enum(const std::string& key, const toml::node& n, const std::vector<std::pair<std::string, E>>& names) {
  const auto s = n.value_exact<std::string>();
  std::string allowed;
  for (const auto& [name, value] : names) allowed += (allowed.empty() ? "" : ", ") + name;
  if (!s) wrong_type(key, "a string (one of " + allowed + ")", n);
  for (const auto& [name, value] : names)
    if (*s == name) return value;
  throw ConfigError(key, "unknown value \"" + *s + "\"; expected one of " + allowed);
}

using DoubleRef = double& (*)(SimConfig&);
using IntRef = int& (*)(SimConfig&);
using OptionalRef = std::optional<double>& (*)(SimConfig&);

Field double_field(DoubleRef ref, DoubleCheck check = any_value) {
  return {"float", [ref, check](SimConfig& c, const toml::node& n, const std::string& key) {
            ref(c) = read_double(key, n, check);
          }};
}
Field optional_double_field(OptionalRef ref) {
  return {"float", [ref](SimConfig& c, const toml::node& n, const std::string& key) {
            ref(c) = read_double(key, n, any_value);
          }};
}
Field int_field(IntRef ref, IntRange range, IntCheck check = nullptr) {
  return {"integer " + std::to_string(range.lo) + ".." + std::to_string(range.hi),
          [ref, range, check](SimConfig& c, const toml::node& n, const std::string& key) {
            ref(c) = static_cast<int>(read_int(key, n, check, range));  // in range, so it fits
          }};
}
template <typename E>
Field enum_field(E& (*ref)(SimConfig&), std::vector<std::pair<std::string, E>> names) {
  std::string allowed;
  for (const auto& p : names) allowed += (allowed.empty() ? "" : "|") + p.first;
  return {"string " + allowed, [ref, names](SimConfig& c, const toml::node& n, const std::string& key) {
            ref(c) = read_enum(key, n, names);
          }};
}

const std::vector<std::pair<std::string, Axis>> kAxisNames = {{"x", Axis::X}, {"y", Axis::Y}};

// Every accepted key, in the order of --help-config (and of to_toml()).
const std::vector<std::pair<std::string, Field>>& fields() {
  static const std::vector<std::pair<std::string, Field>> table = {
      {"model.g", double_field([](SimConfig& c) -> double& { return c.g; }, positive)},
      {"model.l", double_field([](SimConfig& c) -> double& { return c.l; }, positive)},
      {"horizon.N", int_field([](SimConfig& c) -> int& { return c.N; }, {1, 100000}, supported_horizon)},
      {"horizon.T_c", double_field([](SimConfig& c) -> double& { return c.T_c; }, positive)},
      {"horizon.n", int_field([](SimConfig& c) -> int& { return c.n; }, {1, 100000}, supported_coupling)},
      {"horizon.tail", enum_field<TailMode>([](SimConfig& c) -> TailMode& { return c.tail; },
                                            {{"hold", TailMode::Hold}, {"truncated", TailMode::Truncated}})},
      {"horizon.w_prev", double_field([](SimConfig& c) -> double& { return c.w_prev; }, non_negative)},
      {"gait.s_x", double_field([](SimConfig& c) -> double& { return c.gait.s_x; })},
      {"gait.s_y", double_field([](SimConfig& c) -> double& { return c.gait.s_y; }, non_negative)},
      {"gait.d_x", double_field([](SimConfig& c) -> double& { return c.gait.d_x; }, positive)},
      {"gait.d_y", double_field([](SimConfig& c) -> double& { return c.gait.d_y; }, positive)},
      {"gait.steps", int_field([](SimConfig& c) -> int& { return c.gait.steps; }, {1, kMaxSteps})},
      {"gait.T_ss", double_field([](SimConfig& c) -> double& { return c.gait.T_ss; }, positive)},
      {"gait.T_ds", double_field([](SimConfig& c) -> double& { return c.gait.T_ds; }, non_negative)},
      {"gait.T_init", double_field([](SimConfig& c) -> double& { return c.gait.T_init; }, non_negative)},
      {"gait.init_region",
       enum_field<InitRegion>([](SimConfig& c) -> InitRegion& { return c.gait.init_region; },
                              {{"hull", InitRegion::Hull}, {"moving", InitRegion::Moving}})},
      {"gait.plan_end", enum_field<PlanEnd>([](SimConfig& c) -> PlanEnd& { return c.gait.plan_end; },
                                            {{"continue", PlanEnd::Continue}, {"stop", PlanEnd::Stop}})},
      {"gait.first", enum_field<Foot>([](SimConfig& c) -> Foot& { return c.gait.first; },
                                      {{"right", Foot::Right}, {"left", Foot::Left}})},
      {"x.a_min", optional_double_field([](SimConfig& c) -> std::optional<double>& { return c.x.a_min; })},
      {"x.a_max", optional_double_field([](SimConfig& c) -> std::optional<double>& { return c.x.a_max; })},
      {"x.j_min", double_field([](SimConfig& c) -> double& { return c.x.j_min; }, negative)},
      {"x.j_max", double_field([](SimConfig& c) -> double& { return c.x.j_max; }, positive)},
      {"y.a_min", optional_double_field([](SimConfig& c) -> std::optional<double>& { return c.y.a_min; })},
      {"y.a_max", optional_double_field([](SimConfig& c) -> std::optional<double>& { return c.y.a_max; })},
      {"y.j_min", double_field([](SimConfig& c) -> double& { return c.y.j_min; }, negative)},
      {"y.j_max", double_field([](SimConfig& c) -> double& { return c.y.j_max; }, positive)},
      {"scenario.kind",
       enum_field<ScenarioKind>([](SimConfig& c) -> ScenarioKind& { return c.scenario.kind; },
                                {{"sine", ScenarioKind::Sine}, {"random", ScenarioKind::Random},
                                 {"margin", ScenarioKind::Margin}, {"none", ScenarioKind::None}})},
      {"scenario.seed",
       {"integer", [](SimConfig& c, const toml::node& n, const std::string& key) {
          c.scenario.random.seed = static_cast<std::uint64_t>(read_int(key, n, nullptr, {0, INT64_MAX}));
        }}},
      {"scenario.knot_dt", double_field([](SimConfig& c) -> double& { return c.scenario.random.knot_dt; }, positive)},
      {"scenario.random_start", double_field([](SimConfig& c) -> double& { return c.scenario.random.start; }, non_negative)},
      {"scenario.random_x_bound", double_field([](SimConfig& c) -> double& { return c.scenario.random.x_bound; }, non_negative)},
      {"scenario.random_y_bound", double_field([](SimConfig& c) -> double& { return c.scenario.random.y_bound; }, non_negative)},
      {"scenario.sine_start", double_field([](SimConfig& c) -> double& { return c.scenario.sine.start; }, non_negative)},
      {"scenario.sine_x_amp", double_field([](SimConfig& c) -> double& { return c.scenario.sine.x_amp; }, non_negative)},
      {"scenario.sine_x_omega", double_field([](SimConfig& c) -> double& { return c.scenario.sine.x_omega; })},
      {"scenario.sine_y_amp", double_field([](SimConfig& c) -> double& { return c.scenario.sine.y_amp; }, non_negative)},
      {"scenario.sine_y_omega", double_field([](SimConfig& c) -> double& { return c.scenario.sine.y_omega; })},
      {"scenario.axis", enum_field<Axis>([](SimConfig& c) -> Axis& { return c.scenario.margin.axis; }, kAxisNames)},
      {"scenario.A", double_field([](SimConfig& c) -> double& { return c.scenario.margin.A; }, non_negative)},
      {"scenario.f", double_field([](SimConfig& c) -> double& { return c.scenario.margin.f; }, non_negative)},
      {"scenario.margin_start", double_field([](SimConfig& c) -> double& { return c.scenario.margin.start; }, non_negative)},
      {"controller.kind",
       enum_field<ControllerChoice>([](SimConfig& c) -> ControllerChoice& { return c.controller; },
                                    {{to_string(ControllerChoice::C1), ControllerChoice::C1},
                                     {to_string(ControllerChoice::C2), ControllerChoice::C2},
                                     {to_string(ControllerChoice::Both), ControllerChoice::Both}})},
      {"controller.rho_scale", double_field([](SimConfig& c) -> double& { return c.rho_scale; }, positive)},
      {"solver.max_iterations", int_field([](SimConfig& c) -> int& { return c.max_iterations; }, {0, 1000000})},
      {"solver.feasibility_tol", double_field([](SimConfig& c) -> double& { return c.feasibility_tol; }, positive)},
      {"run.duration", double_field([](SimConfig& c) -> double& { return c.duration; }, non_negative)},
      {"run.substeps", int_field([](SimConfig& c) -> int& { return c.substeps; }, {1, 10000})},
      {"margins.amplitude_f", double_field([](SimConfig& c) -> double& { return c.margins.amplitude_f; }, positive)},
      {"margins.amplitude_start", double_field([](SimConfig& c) -> double& { return c.margins.amplitude_start; }, non_negative)},
      {"margins.amplitude_step", double_field([](SimConfig& c) -> double& { return c.margins.amplitude_step; }, positive)},
      {"margins.amplitude_max", double_field([](SimConfig& c) -> double& { return c.margins.amplitude_max; }, positive)},
      {"margins.frequency_A", double_field([](SimConfig& c) -> double& { return c.margins.frequency_A; }, positive)},
      {"margins.frequency_start", double_field([](SimConfig& c) -> double& { return c.margins.frequency_start; }, non_negative)},
      {"margins.frequency_step", double_field([](SimConfig& c) -> double& { return c.margins.frequency_step; }, positive)},
      {"margins.frequency_max", double_field([](SimConfig& c) -> double& { return c.margins.frequency_max; }, positive)},
      {"margins.paper_steps", int_field([](SimConfig& c) -> int& { return c.margins.paper_steps; }, {1, kMaxSteps})},
      {"margins.sustained_steps", int_field([](SimConfig& c) -> int& { return c.margins.sustained_steps; }, {1, kMaxSteps})},
      {"margins.workers", int_field([](SimConfig& c) -> int& { return c.margins.workers; }, {1, 64})},
      {"map.f_min", double_field([](SimConfig& c) -> double& { return c.map.f_min; }, positive)},
      {"map.f_max", double_field([](SimConfig& c) -> double& { return c.map.f_max; }, positive)},
      {"map.f_count", int_field([](SimConfig& c) -> int& { return c.map.f_count; }, {1, kMaxMapCount})},
      {"map.acc_min", double_field([](SimConfig& c) -> double& { return c.map.acc_min; }, non_negative)},
      {"map.acc_max", double_field([](SimConfig& c) -> double& { return c.map.acc_max; }, non_negative)},
      {"map.acc_count", int_field([](SimConfig& c) -> int& { return c.map.acc_count; }, {1, kMaxMapCount})},
      {"map.steps", int_field([](SimConfig& c) -> int& { return c.map.steps; }, {1, kMaxSteps})},
      {"report.plan_at_sine", double_field([](SimConfig& c) -> double& { return c.report.plan_at_sine; }, non_negative)},
      {"report.plan_at_random", double_field([](SimConfig& c) -> double& { return c.report.plan_at_random; }, non_negative)},
      {"start.policy", enum_field<StartPolicy>([](SimConfig& c) -> StartPolicy& { return c.start.policy; },
                                               {{"none", StartPolicy::None}, {"wait", StartPolicy::Wait},
                                                {"refuse", StartPolicy::Refuse}})},
      {"start.max_wait", double_field([](SimConfig& c) -> double& { return c.start.max_wait; }, non_negative)},
      {"planner.scenario", enum_field<tools::PlannerScenario>([](SimConfig& c) -> tools::PlannerScenario& { return c.planner.scenario; },
                                                              planner_names())},
      {"planner.steps", int_field([](SimConfig& c) -> int& { return c.planner.steps; }, {1, PL::kStepsMax})},
      {"planner.turn_radius", double_field([](SimConfig& c) -> double& { return c.planner.turn_radius; }, planner_radius)},
      {"planner.turn_angle", double_field([](SimConfig& c) -> double& { return c.planner.turn_angle; }, planner_angle)},
      {"planner.side_step", double_field([](SimConfig& c) -> double& { return c.planner.side_step; }, planner_side)},
      {"planner.pause", double_field([](SimConfig& c) -> double& { return c.planner.pause; }, planner_pause)},
      {"planner.restart_lead", double_field([](SimConfig& c) -> double& { return c.planner.restart_lead; }, planner_lead)},
      {"planner.event_at", double_field([](SimConfig& c) -> double& { return c.planner.event_at; }, planner_event)},
      {"planner.replan_stride", double_field([](SimConfig& c) -> double& { return c.planner.replan_stride; }, planner_stride)},
      {"planner.infeasible_offset", double_field([](SimConfig& c) -> double& { return c.planner.infeasible_offset; }, planner_offset)},
      {"planner.settle", double_field([](SimConfig& c) -> double& { return c.planner.settle; }, planner_settle)},
  };
  return table;
}

const Field* find_field(const std::string& key) {
  for (const auto& [name, field] : fields())
    if (name == key) return &field;
  return nullptr;
}

bool is_section(const std::string& name) {
  const std::string prefix = name + ".";
  for (const auto& [key, field] : fields())
    if (key.compare(0, prefix.size(), prefix) == 0) return true;
  return false;
}

std::string where(const toml::node& n, const std::string& origin) {
  const auto& src = n.source();
  if (origin.empty() || !src.begin) return "";
  return " (" + origin + ":" + std::to_string(src.begin.line) + ")";
}

// The key that makes a run's tick count what it is: the duration's key, or T_c when dt is the
// smaller of the two against the defaults.
std::string tick_key(const SimConfig& c, const char* steps_key) {
  const SimConfig d;
  const double dt_ratio = d.dt() / c.dt();
  const double dur_ratio = c.run_duration() / d.run_duration();
  if (dt_ratio >= dur_ratio) return "horizon.T_c";
  return c.duration > 0.0 ? "run.duration" : steps_key;
}

// Every count a run derives from the configuration, in double, before any of it is used.
void validate_counts(const SimConfig& c) {
  const double ticks = run_ticks(c.run_duration(), c.dt());
  const std::string key = tick_key(c, "gait.steps");
  if (!(ticks >= 1.0))
    throw ConfigError(c.duration > 0.0 ? "run.duration" : key,
                      "gives a run of no tick (duration " + format_double(c.run_duration()) + " s, dt " +
                          format_double(c.dt()) + " s)");
  if (!(ticks <= kMaxTicksPerRun))
    throw ConfigError(key, "gives " + format_count(ticks) + " ticks per run; at most " + format_count(kMaxTicksPerRun));
  for (const auto& [steps, steps_key] : {std::pair<int, const char*>{c.margins.paper_steps, "margins.paper_steps"},
                                         {c.margins.sustained_steps, "margins.sustained_steps"},
                                         {c.map.steps, "map.steps"}}) {
    SimConfig m = c;
    m.gait.steps = steps;
    m.duration = 0.0;
    const double t = run_ticks(m.run_duration(), m.dt());
    if (!(t <= kMaxTicksPerRun))
      throw ConfigError(tick_key(m, steps_key),
                        "gives " + format_count(t) + " ticks per run; at most " + format_count(kMaxTicksPerRun));
  }
  const double knots = (c.run_duration() + c.T_c) / c.scenario.random.knot_dt + 2.0;
  if (!(knots <= kMaxKnots))
    throw ConfigError("scenario.knot_dt", "gives " + format_count(knots) + " knots per run; at most " +
                                              format_count(kMaxKnots) + " (raise scenario.knot_dt)");
  const MarginsConfig& g = c.margins;
  (void)checked_grid_count(g.amplitude_start, g.amplitude_step, g.amplitude_max, "margins.amplitude_step");
  (void)checked_grid_count(g.frequency_start, g.frequency_step, g.frequency_max, "margins.frequency_step");
}

// Cross-field rules, after every key is in. Each names the key it blames.
void validate_whole(const SimConfig& c) {
  if (c.n > c.N) throw ConfigError("horizon.n", "must be <= horizon.N");
  const double dt = c.T_c / c.N;
  if (!(dt > 0.0) || !std::isfinite(dt)) throw ConfigError("horizon.T_c", "gives no usable dt = T_c / N");
  for (const Axis a : {Axis::X, Axis::Y}) {
    const AxisBoundsConfig& b = c.bounds(a);
    const std::string s = a == Axis::X ? "x" : "y";
    if (b.a_min && b.a_max && *b.a_min > *b.a_max)
      throw ConfigError(s + ".a_min", "must be <= " + s + ".a_max");
  }
  if (c.map.f_min > c.map.f_max) throw ConfigError("map.f_min", "must be <= map.f_max");
  if (c.map.acc_min > c.map.acc_max) throw ConfigError("map.acc_min", "must be <= map.acc_max");
  if (c.margins.amplitude_start > c.margins.amplitude_max)
    throw ConfigError("margins.amplitude_start", "must be <= margins.amplitude_max");
  if (c.margins.frequency_start > c.margins.frequency_max)
    throw ConfigError("margins.frequency_start", "must be <= margins.frequency_max");
  if (c.scenario.kind == ScenarioKind::Margin && !(c.scenario.margin.f > 0.0))
    throw ConfigError("scenario.f", "must be > 0 for the margin scenario");
  validate_counts(c);
}

void apply_table(SimConfig& c, const toml::table& root, const std::string& origin) {
  for (const auto& [section_key, section_node] : root) {
    const std::string section(section_key.str());
    const toml::table* section_table = section_node.as_table();
    if (!section_table) {
      if (is_section(section))
        throw ConfigError(section, "expected a table [" + section + "], got " + describe_node(section_node) +
                                       where(section_node, origin));
      throw ConfigError(section, "unknown key" + where(section_node, origin));
    }
    if (!is_section(section)) throw ConfigError(section, "unknown section" + where(section_node, origin));
    for (const auto& [key_node, value] : *section_table) {
      const std::string key = section + "." + std::string(key_node.str());
      const Field* field = find_field(key);
      if (!field) throw ConfigError(key, "unknown key" + where(value, origin));
      try {
        field->apply(c, value, key);
      } catch (const ConfigError& e) {
        throw ConfigError(e.key(), std::string(e.what()).substr(e.key().size() + 2) + where(value, origin));
      }
    }
  }
}

// A --set value: a TOML value if it parses as one, else a bare string.
toml::table parse_set(const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ConfigError(assignment, "--set needs section.key=value");
  const std::string key = assignment.substr(0, eq);
  const std::string value = assignment.substr(eq + 1);
  const auto dot = key.find('.');
  if (dot == std::string::npos || dot == 0 || dot + 1 == key.size() || key.find('.', dot + 1) != std::string::npos)
    throw ConfigError(key, "--set keys are section.key (e.g. horizon.N=50)");
  const std::string section = key.substr(0, dot), name = key.substr(dot + 1);
  toml::table out;
  toml::table inner;
  try {
    toml::table parsed = toml::parse("v = " + value);
    const toml::node* v = parsed.get("v");
    if (!v) throw ConfigError(key, "--set value does not parse");
    inner.insert(name, *v);
  } catch (const toml::parse_error&) {
    inner.insert(name, value);
  }
  out.insert(section, std::move(inner));
  return out;
}

}  // namespace

SimConfig load_config(const std::string& file, const std::vector<std::string>& sets) {
  SimConfig c;
  if (!file.empty()) {
    namespace fs = std::filesystem;
    std::error_code ec;
    const fs::file_status st = fs::status(file, ec);
    if (ec || !fs::exists(st)) throw ConfigError(file, "cannot read the configuration file: no such file");
    if (fs::is_directory(st)) throw ConfigError(file, "cannot read the configuration file: it is a directory");
    if (!fs::is_regular_file(st))
      throw ConfigError(file, "cannot read the configuration file: not a regular file");
    const std::uintmax_t size = fs::file_size(file, ec);
    if (ec) throw ConfigError(file, "cannot read the configuration file: " + ec.message());
    if (size > kMaxConfigFileBytes)
      throw ConfigError(file, "configuration file of " + std::to_string(size) + " bytes; at most " +
                                  std::to_string(kMaxConfigFileBytes));
    std::string text;
    {
      std::ifstream in(file, std::ios::binary);
      if (!in) throw ConfigError(file, "cannot read the configuration file: permission denied or I/O error");
      text.resize(static_cast<std::size_t>(size));
      in.read(text.data(), static_cast<std::streamsize>(size));
      if (static_cast<std::uintmax_t>(in.gcount()) != size)
        throw ConfigError(file, "cannot read the configuration file: short read");
    }
    toml::table root;
    try {
      root = toml::parse(text, file);
    } catch (const toml::parse_error& e) {
      const auto& src = e.source();
      throw ConfigError(file, "TOML syntax error at line " + std::to_string(src.begin.line) + ": " +
                                  std::string(e.description()));
    }
    apply_table(c, root, file);
  }
  for (const std::string& s : sets) apply_table(c, parse_set(s), "");
  validate_whole(c);
  return c;
}

std::string to_toml(const SimConfig& c) {
  // Same sections and keys, in the same order, as the registry above (the round-trip test checks it).
  std::ostringstream out;
  auto d = [](double v) { return format_double(v); };
  const char* tail = to_string(c.tail);
  auto axis_name = [](Axis a) { return a == Axis::X ? "x" : "y"; };
  const char* controller = to_string(c.controller);
  out << "[model]\ng = " << d(c.g) << "\nl = " << d(c.l) << "\n\n";
  out << "[horizon]\nN = " << c.N << "\nT_c = " << d(c.T_c) << "\nn = " << c.n << "\ntail = \"" << tail
      << "\"\nw_prev = " << d(c.w_prev) << "\n\n";
  const auto& g = c.gait;
  out << "[gait]\ns_x = " << d(g.s_x) << "\ns_y = " << d(g.s_y) << "\nd_x = " << d(g.d_x) << "\nd_y = " << d(g.d_y)
      << "\nsteps = " << g.steps << "\nT_ss = " << d(g.T_ss) << "\nT_ds = " << d(g.T_ds) << "\nT_init = " << d(g.T_init)
      << "\ninit_region = \"" << (g.init_region == InitRegion::Hull ? "hull" : "moving") << "\"\nplan_end = \""
      << (g.plan_end == PlanEnd::Continue ? "continue" : "stop") << "\"\nfirst = \""
      << (g.first == Foot::Right ? "right" : "left") << "\"\n\n";
  for (const Axis a : {Axis::X, Axis::Y}) {
    const AxisBoundsConfig& b = c.bounds(a);
    out << "[" << axis_name(a) << "]\n";
    if (b.a_min) out << "a_min = " << d(*b.a_min) << "\n";
    else out << "# a_min: from the scenario\n";
    if (b.a_max) out << "a_max = " << d(*b.a_max) << "\n";
    else out << "# a_max: from the scenario\n";
    out << "j_min = " << d(b.j_min) << "\nj_max = " << d(b.j_max) << "\n\n";
  }
  const auto& s = c.scenario;
  out << "[scenario]\nkind = \"" << to_string(s.kind) << "\"\nseed = " << s.random.seed
      << "\nknot_dt = " << d(s.random.knot_dt) << "\nrandom_start = " << d(s.random.start)
      << "\nrandom_x_bound = " << d(s.random.x_bound) << "\nrandom_y_bound = " << d(s.random.y_bound)
      << "\nsine_start = " << d(s.sine.start) << "\nsine_x_amp = " << d(s.sine.x_amp)
      << "\nsine_x_omega = " << d(s.sine.x_omega) << "\nsine_y_amp = " << d(s.sine.y_amp)
      << "\nsine_y_omega = " << d(s.sine.y_omega) << "\naxis = \"" << axis_name(s.margin.axis)
      << "\"\nA = " << d(s.margin.A) << "\nf = " << d(s.margin.f)
      << "\nmargin_start = " << d(s.margin.start) << "\n\n";
  out << "[controller]\nkind = \"" << controller << "\"\nrho_scale = " << d(c.rho_scale) << "\n\n";
  out << "[solver]\nmax_iterations = " << c.max_iterations << "\nfeasibility_tol = " << d(c.feasibility_tol)
      << "\n\n";
  out << "[run]\nduration = " << d(c.duration) << "\nsubsteps = " << c.substeps << "\n\n";
  const auto& m = c.margins;
  out << "[margins]\namplitude_f = " << d(m.amplitude_f) << "\namplitude_start = " << d(m.amplitude_start)
      << "\namplitude_step = " << d(m.amplitude_step) << "\namplitude_max = " << d(m.amplitude_max)
      << "\nfrequency_A = " << d(m.frequency_A) << "\nfrequency_start = " << d(m.frequency_start)
      << "\nfrequency_step = " << d(m.frequency_step) << "\nfrequency_max = " << d(m.frequency_max)
      << "\npaper_steps = " << m.paper_steps << "\nsustained_steps = " << m.sustained_steps
      << "\nworkers = " << m.workers << "\n\n";
  const auto& p = c.map;
  out << "[map]\nf_min = " << d(p.f_min) << "\nf_max = " << d(p.f_max) << "\nf_count = " << p.f_count
      << "\nacc_min = " << d(p.acc_min) << "\nacc_max = " << d(p.acc_max) << "\nacc_count = " << p.acc_count
      << "\nsteps = " << p.steps << "\n\n";
  out << "[report]\nplan_at_sine = " << d(c.report.plan_at_sine) << "\nplan_at_random = " << d(c.report.plan_at_random)
      << "\n";
  // [start] only when it differs from the defaults: a configuration without a start policy prints
  // exactly as it did before the policy existed.
  if (c.start.policy != StartConfig{}.policy || c.start.max_wait != StartConfig{}.max_wait)
    out << "\n[start]\npolicy = \"" << to_string(c.start.policy) << "\"\nmax_wait = " << d(c.start.max_wait) << "\n";
  // [planner] likewise only when a key differs from its default.
  const tools::PlannerConfig& pl = c.planner;
  const tools::PlannerConfig q{};
  if (pl.scenario != q.scenario || pl.steps != q.steps || pl.turn_radius != q.turn_radius || pl.turn_angle != q.turn_angle ||
      pl.side_step != q.side_step || pl.pause != q.pause || pl.restart_lead != q.restart_lead || pl.event_at != q.event_at || pl.replan_stride != q.replan_stride ||
      pl.infeasible_offset != q.infeasible_offset || pl.settle != q.settle)
    out << "\n[planner]\nscenario = \"" << tools::to_string(pl.scenario) << "\"\nsteps = " << pl.steps
        << "\nturn_radius = " << d(pl.turn_radius) << "\nturn_angle = " << d(pl.turn_angle) << "\nside_step = " << d(pl.side_step)
        << "\npause = " << d(pl.pause) << "\nrestart_lead = " << d(pl.restart_lead) << "\nevent_at = " << d(pl.event_at) << "\nreplan_stride = " << d(pl.replan_stride)
        << "\ninfeasible_offset = " << d(pl.infeasible_offset) << "\nsettle = " << d(pl.settle) << "\n";
  return out.str();
}

std::string describe_keys() {
  std::string s;
  for (const auto& [key, field] : fields()) s += "  " + key + " (" + field.type_name + ")\n";
  return s;
}

}  // namespace cmpc::sim
