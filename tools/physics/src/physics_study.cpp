#include "cmpc_physics/physics_study.hpp"

#include <chrono>
#include <cmath>

#include "cmpc_physics/physics_run.hpp"
#include "cmpc_tools/atomic_output.hpp"

namespace cmpc::physics {

namespace {

constexpr double kTwoPi = 6.283185307179586;

std::string value_text(const std::optional<double>& v, const char* fmt) {
  if (!v) return "-";
  char b[32];
  std::snprintf(b, sizeof b, fmt, *v);
  return b;
}

// The physics walk up the grid: one run per value, both criteria from it.
void walk_physics(const PhysicsConfig& base, PhysicsMarginRow& row) {
  const sim::MarginsConfig& m = base.host.sim.margins;
  const int steps = base.host.sim.gait.steps;
  bool contract_done = false, physical_done = false;
  for (int i = 0; i < row.grid.count && !(contract_done && physical_done); ++i) {
    const double v = row.grid.value(i);
    const double w = kTwoPi * m.amplitude_f;
    PhysicsConfig c = base;
    c.host.sim = row.kind == sim::MarginKind::Amplitude
                     ? sim::margin_run_config(base.host.sim, steps, base.host.sim.tail, row.axis, v / (w * w), m.amplitude_f)
                     : sim::margin_run_config(base.host.sim, steps, base.host.sim.tail, row.axis, m.frequency_A, v);
    refresh_loop_settings(c);
    PhysicsRunOptions o;
    o.record = false;
    const PhysicsRunResult r = run_physics(c, row.controller, o);
    auto note = [&](sim::MarginSearchResult& s, bool failed, double t, bool& done) {
      if (done) return;
      ++s.runs;
      if (!failed) {
        s.margin = v;
        return;
      }
      s.first_fail = v;
      s.first_fail_time = t;
      s.first_fail_index = i;
      done = true;
    };
    note(row.contract, r.contract_failed(), r.contract_fail_time(), contract_done);
    if (!physical_done && r.physical.failed())
      row.first_physical_failure = std::string(to_string(r.physical.kind)) + ": " + r.physical.detail;
    note(row.physical, r.physical.failed(), r.physical.time, physical_done);
  }
}

}  // namespace

void refresh_loop_settings(PhysicsConfig& c) { sil::retranslate_from_sim(c.host); }

std::vector<PhysicsMarginRow> run_physics_margins(const PhysicsConfig& base_in, bool full, std::FILE* progress,
                                                  MarginKinds kinds) {
  PhysicsConfig base = base_in;
  sim::MarginsConfig& m = base.host.sim.margins;
  if (!full) {
    m.amplitude_start = 0.1;
    m.amplitude_step = 0.1;
    m.frequency_start = 0.25;
    m.frequency_step = 0.25;
  }
  std::vector<PhysicsMarginRow> rows;
  for (sim::MarginKind kind : {sim::MarginKind::Amplitude, sim::MarginKind::Frequency}) {
    if ((kind == sim::MarginKind::Amplitude && kinds == MarginKinds::Frequency) ||
        (kind == sim::MarginKind::Frequency && kinds == MarginKinds::Amplitude))
      continue;
    for (Axis axis : {Axis::X, Axis::Y})
      for (sim::ControllerKind id : {sim::ControllerKind::Contingency, sim::ControllerKind::Regular}) {
        PhysicsMarginRow r;
        r.kind = kind;
        r.axis = axis;
        r.controller = id;
        r.grid = kind == sim::MarginKind::Amplitude
                     ? sim::MarginGrid::from_range(m.amplitude_start, m.amplitude_step, m.amplitude_max, "margins.amplitude_step")
                     : sim::MarginGrid::from_range(m.frequency_start, m.frequency_step, m.frequency_max, "margins.frequency_step");
        rows.push_back(r);
      }
  }
  if (progress) {
    int bound = 0;
    for (const PhysicsMarginRow& r : rows) bound += 2 * r.grid.count;  // the LIP's walk and the physics walk
    std::fprintf(progress, "physics margins: %zu searches, at most %d closed-loop runs (each walk stops at its failure)\n",
                 rows.size(), bound);
  }
  sim::Progress prog(progress, "physics margins", static_cast<int>(rows.size()));
  sim::parallel_for(static_cast<int>(rows.size()), std::max(1, m.workers), [&](int i) {
    PhysicsMarginRow& r = rows[static_cast<std::size_t>(i)];
    const auto t0 = std::chrono::steady_clock::now();
    sim::MarginJob job;
    job.protocol = "physics";
    job.steps = base.host.sim.gait.steps;
    job.tail = base.host.sim.tail;
    job.kind = r.kind;
    job.axis = r.axis;
    job.controller = r.controller;
    r.lip = sim::run_margin_job(base.host.sim, job).result;
    walk_physics(base, r);
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    prog.advance(r.lip.runs + r.physical.runs);
  });
  return rows;
}

void write_physics_margins_csv(const std::string& path, const std::vector<PhysicsMarginRow>& rows) {
  tools::AtomicFile f(path);
  f.write("kind,axis,controller,grid_start,grid_step,lip_margin,lip_first_fail,physics_contract_margin,"
          "physics_contract_first_fail,physical_margin,physical_first_fail,physical_first_fail_time,physical_failure,"
          "physics_runs,seconds\n");
  for (const PhysicsMarginRow& r : rows)
    f.printf("%s,%s,%s,%.6g,%.6g,%s,%s,%s,%s,%s,%s,%.4f,\"%s\",%d,%.2f\n", sim::to_string(r.kind), sim::axis_name(r.axis),
             sim::to_string(r.controller), r.grid.start, r.grid.step, value_text(r.lip.margin, "%.6g").c_str(),
             value_text(r.lip.first_fail, "%.6g").c_str(), value_text(r.contract.margin, "%.6g").c_str(),
             value_text(r.contract.first_fail, "%.6g").c_str(), value_text(r.physical.margin, "%.6g").c_str(),
             value_text(r.physical.first_fail, "%.6g").c_str(), r.physical.first_fail_time,
             r.first_physical_failure.c_str(), r.physical.runs, r.seconds);
  f.commit();
}

std::string physics_margins_markdown(const std::vector<PhysicsMarginRow>& rows) {
  std::string s =
      "| margin | axis | controller | LIP study (contract) | physics loop, contract | physics loop, physical | "
      "first physical failure |\n|---|---|---|---|---|---|---|\n";
  for (const PhysicsMarginRow& r : rows) {
    const bool amp = r.kind == sim::MarginKind::Amplitude;
    const char* fmt = amp ? "%.2f m/s^2" : "%.2f Hz";
    auto cell = [&](const sim::MarginSearchResult& x) {
      if (x.no_failure_in_grid()) return ">= " + value_text(x.margin, fmt) + " (no failure in the grid)";
      return x.margin ? value_text(x.margin, fmt) : std::string("< grid start");
    };
    s += std::string("| ") + sim::to_string(r.kind) + " | " + sim::axis_name(r.axis) + " | " +
         sim::controller_label(r.controller) + " | " + cell(r.lip) + " | " + cell(r.contract) + " | " +
         cell(r.physical) + " | " + (r.first_physical_failure.empty() ? "-" : r.first_physical_failure) + " |\n";
  }
  return s;
}

}  // namespace cmpc::physics
