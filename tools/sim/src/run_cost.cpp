#include "cmpc_sim/run_cost.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>
#include <vector>

#include "cmpc_sim/closed_loop.hpp"

namespace cmpc::sim {

const char* to_string(Command c) {
  switch (c) {
    case Command::Run: return "run";
    case Command::Margins: return "margins";
    case Command::Map: return "map";
    case Command::Report: return "report";
  }
  return "?";
}

namespace {

double seconds_per_tick(const SimConfig& c) { return kTickBaseSeconds + kTickPerNSeconds * c.N; }

double walk_ticks(const SimConfig& c, int steps) {
  SimConfig m = c;
  m.gait.steps = steps;
  m.duration = 0.0;
  return run_ticks(m.run_duration(), m.dt());
}

// The key whose value, against its default, grows the cost most. Candidates are (key, ratio).
std::string largest(const std::vector<std::pair<std::string, double>>& ratios) {
  auto best = ratios.front();
  for (const auto& r : ratios)
    if (r.second > best.second) best = r;
  return best.first;
}

// A recorded tick (TickRecord) and what the vector around it costs; plans are small.
constexpr double kRecordedTickBytes = static_cast<double>(sizeof(TickRecord));

RunCost scenario_cost(const SimConfig& c, double runs) {
  const SimConfig d;
  RunCost r;
  const double ticks = run_ticks(c.run_duration(), c.dt());
  r.ticks = ticks * runs;
  const double knots = (c.run_duration() + c.T_c) / c.scenario.random.knot_dt + 2.0;
  // `run` keeps every axis run's ticks until it has written them; the knots are per axis.
  r.bytes = runs * ticks * kRecordedTickBytes + 2.0 * knots * sizeof(double);
  r.seconds = r.ticks * seconds_per_tick(c);
  const double knot_ratio =
      c.scenario.kind == ScenarioKind::Random ? d.scenario.random.knot_dt / c.scenario.random.knot_dt : 0.0;
  r.key = largest({{"horizon.T_c", d.dt() / c.dt()},
                   {c.duration > 0.0 ? "run.duration" : "gait.steps", c.run_duration() / d.run_duration()},
                   {"scenario.knot_dt", knot_ratio}});
  return r;
}

RunCost margins_cost(const SimConfig& c, int workers) {
  const SimConfig d;
  const MarginsConfig& m = c.margins;
  const double amp = checked_grid_count(m.amplitude_start, m.amplitude_step, m.amplitude_max, "margins.amplitude_step");
  const double freq = checked_grid_count(m.frequency_start, m.frequency_step, m.frequency_max, "margins.frequency_step");
  const double d_amp = checked_grid_count(d.margins.amplitude_start, d.margins.amplitude_step, d.margins.amplitude_max, "");
  const double d_freq = checked_grid_count(d.margins.frequency_start, d.margins.frequency_step, d.margins.frequency_max, "");
  // 2 tails x 2 axes x 2 controllers per (protocol, kind); each search walks at most its grid.
  const double per_kind = 8.0;
  const double ticks = per_kind * (amp + freq) * (walk_ticks(c, m.paper_steps) + walk_ticks(c, m.sustained_steps));
  RunCost r;
  r.ticks = ticks;
  r.bytes = 64.0 * 1024 * (amp + freq);  // results only: sweeps record no ticks
  r.seconds = ticks * seconds_per_tick(c) / std::max(1, workers);
  r.key = largest({{"margins.amplitude_step", amp / d_amp},
                   {"margins.frequency_step", freq / d_freq},
                   {"margins.sustained_steps", static_cast<double>(m.sustained_steps) / d.margins.sustained_steps},
                   {"margins.paper_steps", static_cast<double>(m.paper_steps) / d.margins.paper_steps},
                   {"horizon.T_c", d.dt() / c.dt()}});
  return r;
}

RunCost map_cost(const SimConfig& c, int workers) {
  const SimConfig d;
  const double cells = 8.0 * c.map.f_count * c.map.acc_count;
  RunCost r;
  r.ticks = cells * walk_ticks(c, c.map.steps);
  r.bytes = cells * 128.0;
  r.seconds = r.ticks * seconds_per_tick(c) / std::max(1, workers);
  r.key = largest({{"map.f_count", static_cast<double>(c.map.f_count) / d.map.f_count},
                   {"map.acc_count", static_cast<double>(c.map.acc_count) / d.map.acc_count},
                   {"map.steps", static_cast<double>(c.map.steps) / d.map.steps},
                   {"horizon.T_c", d.dt() / c.dt()}});
  return r;
}

std::string human_seconds(double s) {
  char buf[48];
  if (s < 120) std::snprintf(buf, sizeof buf, "%.0f s", s);
  else if (s < 7200) std::snprintf(buf, sizeof buf, "%.1f min", s / 60);
  else std::snprintf(buf, sizeof buf, "%.1f h", s / 3600);
  return buf;
}

std::string human_bytes(double b) {
  char buf[48];
  if (b < 1e9) std::snprintf(buf, sizeof buf, "%.0f MB", b / 1e6);
  else std::snprintf(buf, sizeof buf, "%.1f GB", b / 1e9);
  return buf;
}

}  // namespace

RunCost estimate_cost(const SimConfig& c, Command cmd, int workers) {
  switch (cmd) {
    case Command::Run: {
      const double runs = (c.controller == ControllerChoice::Both ? 2.0 : 1.0) *
                          (c.scenario.kind == ScenarioKind::Margin ? 1.0 : 2.0);
      return scenario_cost(c, runs);
    }
    case Command::Margins: return margins_cost(c, workers);
    case Command::Map: return map_cost(c, workers);
    case Command::Report: {
      // Both tails x (sine, random), both controllers, both axes; then Table II and the maps.
      SimConfig s = c;
      s.scenario.kind = ScenarioKind::Random;
      RunCost r = scenario_cost(s, 4.0);
      r.ticks *= 4.0;  // 2 tails x 2 scenarios, each run kept until written
      r.seconds *= 4.0;
      const RunCost m = margins_cost(c, workers);
      const RunCost p = map_cost(c, workers);
      const std::string key = r.seconds >= m.seconds && r.seconds >= p.seconds ? r.key
                              : m.seconds >= p.seconds                          ? m.key
                                                                                : p.key;
      // The certified start (report.cpp, start.policy = wait): Table II's paper protocol once more.
      const double paper = walk_ticks(c, c.margins.paper_steps);
      const double share = paper / (paper + walk_ticks(c, c.margins.sustained_steps));
      r.ticks += m.ticks * (1.0 + share) + p.ticks;
      r.seconds += m.seconds * (1.0 + share) + p.seconds;
      r.bytes = std::max({r.bytes, m.bytes, p.bytes});
      r.key = key;
      return r;
    }
  }
  return {};
}

void check_core_accepts(const SimConfig& c, Axis axis, const SurfaceMotion& motion) {
  const AxisControllerParams<double> p = axis_params(c, axis, motion);
  if (validate(p.bounds) == Status::Ok) return;
  const AxisBoundsConfig& b = c.bounds(axis);
  const std::string s = axis_name(axis);
  const std::string key = b.a_min ? s + ".a_min" : b.a_max ? s + ".a_max" : s + ".j_min";
  char buf[160];
  std::snprintf(buf, sizeof buf, "core refuses the disturbance bounds a_min = %.6g > a_max = %.6g (%s)",
                p.bounds.a_min, p.bounds.a_max, b.a_min && b.a_max ? "both given" : "the other is the scenario's bound");
  throw ConfigError(key, buf);
}

void check_core_accepts(const SimConfig& c) {
  for (const Axis a : {Axis::X, Axis::Y}) check_core_accepts(c, a, SurfaceMotion(c.scenario, a, c.run_duration() + c.T_c));
}

std::string describe(const RunCost& cost) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.3g ticks", cost.ticks);
  return std::string(buf) + ", ~" + human_seconds(cost.seconds) + ", ~" + human_bytes(cost.bytes);
}

void check_cost(const RunCost& cost, bool allow_large) {
  if (allow_large) return;
  if (cost.seconds > kMaxEstimatedSeconds || cost.bytes > kMaxEstimatedBytes)
    throw ConfigError(cost.key, "the run would take " + describe(cost) + ", beyond the limit of " +
                                    human_seconds(kMaxEstimatedSeconds) + " / " + human_bytes(kMaxEstimatedBytes) +
                                    "; change " + cost.key + " or pass --allow-large");
}

}  // namespace cmpc::sim
