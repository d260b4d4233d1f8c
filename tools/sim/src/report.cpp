#include "cmpc_sim/report.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "cmpc_sim/margins.hpp"
#include "cmpc_sim/scenario_runner.hpp"
#include "cmpc_sim/start_study.hpp"
#include "cmpc_tools/text.hpp"

#ifndef CMPC_SIM_DEFAULT_PLOTS_DIR
#define CMPC_SIM_DEFAULT_PLOTS_DIR "scripts/plots"
#endif

namespace cmpc::sim {

std::string default_plots_dir() { return CMPC_SIM_DEFAULT_PLOTS_DIR; }

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }
constexpr double kTwoPi = 6.283185307179586476925286766559;

// The one number formatter, with the conversions the report uses.
std::string f2(double v, const char* fmt = "%.2f") { return cmpc::tools::format_number(v, fmt); }
std::string g3(double v) { return f2(v, "%.3g"); }
std::string g4(double v) { return f2(v, "%.4g"); }


struct Stats {
  std::size_t count = 0;
  double median = 0.0, p99 = 0.0, max = 0.0;
};
Stats stats_of(std::vector<double> v) {
  Stats s;
  s.count = v.size();
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  s.median = v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
  s.p99 = v[std::min(v.size() - 1, static_cast<std::size_t>(0.99 * static_cast<double>(v.size())))];
  s.max = v.back();
  return s;
}

// ---------------------------------------------------------------------------------------------
// What the study measured; filled phase by phase, then written out section by section.

struct ScenarioSet {
  TailMode tail;
  std::vector<ScenarioRunResult> runs;  // sine, random
};

// The margin scenario at zero amplitude (bounds [0, 0]): does the walk itself pass?
struct Undisturbed {
  std::string protocol;
  TailMode tail;
  Axis axis;
  ControllerKind controller;
  RunOutcome outcome;
};

struct Study {
  std::string load_average = "unknown";
  std::vector<ScenarioSet> sets;
  std::vector<MarginJobResult> margins;
  std::vector<MapCell> cells;
  std::vector<InitialLimit> limits;  // x hold, x truncated, y hold, y truncated
  std::vector<Undisturbed> undisturbed;
  std::vector<MarginJobResult> stop_margins;  // protocol paper, tail hold, gait.plan_end = stop
  std::optional<SensitivityRun> sensitivity;
  std::string sensitivity_figure;  // relative to the report
  std::string sensitivity_csv;
  std::string sensitivity_note;    // why it is absent
  std::string sensitivity_config_note;  // non-empty: computed with another configuration
  std::string plot_cmd;
  int plot_status = -1;
  CertifiedStudy certified;             // start.policy = wait (contract section 11)
  std::vector<StartCurvePoint> curves;  // start_certificate.csv
  std::string cert_plot_cmd;
  int cert_plot_status = -1;
  double scen_s = 0, marg_s = 0, map_s = 0, check_s = 0, fig_s = 0, cert_s = 0;
  Clock::time_point start = Clock::now();
};

const MarginJobResult* find_margin(const Study& s, const std::string& protocol, TailMode tail, MarginKind kind, Axis axis,
                                   ControllerKind ctrl) {
  for (const auto& r : s.margins)
    if (r.job.protocol == protocol && r.job.tail == tail && r.job.kind == kind && r.job.axis == axis &&
        r.job.controller == ctrl)
      return &r;
  return nullptr;
}

const MarginJobResult* find_certified(const Study& s, TailMode tail, MarginKind kind, Axis axis, ControllerKind ctrl) {
  for (const auto& r : s.certified.margins)
    if (r.job.tail == tail && r.job.kind == kind && r.job.axis == axis && r.job.controller == ctrl) return &r;
  return nullptr;
}

const CertifiedScenario* find_certified_scenario(const Study& s, TailMode tail, ScenarioKind kind) {
  for (const auto& sc : s.certified.scenarios)
    if (sc.tail == tail && sc.kind == kind) return &sc;
  return nullptr;
}

const InitialLimit* find_limit(const Study& s, Axis axis, TailMode tail) {
  for (const auto& l : s.limits)
    if (l.axis == axis && l.tail == tail) return &l;
  return nullptr;
}

const Undisturbed* find_undisturbed(const Study& s, const std::string& protocol, TailMode tail, Axis axis,
                                    ControllerKind ctrl) {
  for (const auto& u : s.undisturbed)
    if (u.protocol == protocol && u.tail == tail && u.axis == axis && u.controller == ctrl) return &u;
  return nullptr;
}

const ScenarioRunResult* find_scenario(const Study& s, TailMode tail, const std::string& name) {
  for (const auto& set : s.sets)
    if (set.tail == tail)
      for (const auto& r : set.runs)
        if (r.scenario == name) return &r;
  return nullptr;
}

const ControllerOutcome* find_outcome(const ScenarioRunResult& r, ControllerKind id) {
  for (const auto& o : r.outcomes)
    if (o.controller == id) return &o;
  return nullptr;
}

const AxisRunResult* find_axis_run(const ScenarioRunResult& r, ControllerKind id, Axis axis) {
  for (const auto& a : r.runs)
    if (a.controller == id && a.axis == axis) return &a;
  return nullptr;
}

// "step 3, single stance" for a time of the walk.
std::string gait_phase_text(const SimConfig& c, double t) {
  ZmpRegionPlan<double> plan;
  if (plan.configure(c.gait) != Status::Ok) return "?";
  const GaitPhase<double> p = plan.phase(t);
  switch (p.phase) {
    case StancePhase::InitialDouble: return "initial double stance";
    case StancePhase::Single: return "step " + std::to_string(p.step) + ", single stance";
    case StancePhase::Double: return "step " + std::to_string(p.step) + ", double stance";
    case StancePhase::Final: return "final stance";
  }
  return "?";
}

int gait_step(const SimConfig& c, double t) {
  ZmpRegionPlan<double> plan;
  if (plan.configure(c.gait) != Status::Ok) return -1;
  return plan.phase(t).step;
}

// ---------------------------------------------------------------------------------------------
// Phases of the study.

void prepare_output(const SimConfig& c, const ReportOptions& o, Study& s) {
  std::ifstream la("/proc/loadavg");
  std::string one, five, fifteen;
  if (la >> one >> five >> fifteen) s.load_average = one + " " + five + " " + fifteen;
  fs::create_directories(o.out_dir + "/runs");
  fs::create_directories(o.out_dir + "/figures");
  cmpc::tools::write_file_atomically(o.out_dir + "/config_used.toml",
                  "# Effective configuration of this report (file + --set), every key.\n" + to_toml(c));
}

// 1. The paper's scenarios, both controllers, both tails; the configured tail feeds the figures.
void run_scenarios(const SimConfig& c, const ReportOptions& o, Study& s, std::FILE* progress) {
  const auto t0 = Clock::now();
  const TailMode tails[2] = {c.tail, c.tail == TailMode::Hold ? TailMode::Truncated : TailMode::Hold};
  for (TailMode tail : tails) {
    ScenarioSet set{tail, {}};
    for (ScenarioKind kind : {ScenarioKind::Sine, ScenarioKind::Random}) {
      SimConfig sc = c;
      sc.tail = tail;
      sc.controller = ControllerChoice::Both;
      sc.scenario.kind = kind;
      ScenarioRunOptions ro;
      ro.plan_at = {kind == ScenarioKind::Sine ? c.report.plan_at_sine : c.report.plan_at_random};
      set.runs.push_back(run_scenario(sc, ro, o.out_dir + "/runs/" + to_string(tail)));
      if (progress)
        for (const auto& oc : set.runs.back().outcomes)
          std::fprintf(progress, "report: tail %s: %s\n", to_string(tail), summary_line(set.runs.back(), oc).c_str());
    }
    s.sets.push_back(std::move(set));
  }
  s.scen_s = seconds_since(t0);
}

// 2. Table II.
void run_table2(const SimConfig& c, const ReportOptions& o, Study& s, std::FILE* progress) {
  const auto t0 = Clock::now();
  s.margins = run_margin_sweep(c, c.margins.workers, progress);
  s.marg_s = seconds_since(t0);
  write_margins_csv(o.out_dir + "/margins.csv", s.margins);
  cmpc::tools::write_file_atomically(o.out_dir + "/margins.md", margin_table_markdown(s.margins, c.margins));
}

// 3. Margin maps.
void run_maps(const SimConfig& c, const ReportOptions& o, Study& s, std::FILE* progress) {
  const auto t0 = Clock::now();
  s.cells = run_margin_map(c, c.margins.workers, progress);
  s.map_s = seconds_since(t0);
  write_map_csv(o.out_dir + "/margin_map.csv", s.cells);
}

// 4. What the explanations rest on: the t = 0 limits and the undisturbed walks.
void run_checks(const SimConfig& c, const ReportOptions& o, Study& s) {
  const auto t0 = Clock::now();
  for (Axis axis : {Axis::X, Axis::Y})
    for (TailMode tail : {TailMode::Hold, TailMode::Truncated}) s.limits.push_back(initial_amplitude_limit(c, axis, tail));
  write_initial_limit_csv(o.out_dir + "/initial_limit.csv", s.limits);
  const std::pair<const char*, int> protocols[] = {{"paper", c.margins.paper_steps},
                                                   {"sustained", c.margins.sustained_steps}};
  for (const auto& [protocol, steps] : protocols)
    for (TailMode tail : {TailMode::Hold, TailMode::Truncated})
      for (Axis axis : {Axis::X, Axis::Y})
        for (ControllerKind ctrl : {ControllerKind::Contingency, ControllerKind::Regular})
          s.undisturbed.push_back(
              {protocol, tail, axis, ctrl,
               run_margin_case(margin_run_config(c, steps, tail, axis, 0.0, c.margins.amplitude_f), ctrl, axis)});
  // The plan that stops after the simulated steps (contract section 5's alternative), Table II paper/hold.
  SimConfig stop = c;
  stop.gait.plan_end = PlanEnd::Stop;
  std::vector<MarginJob> jobs;
  for (MarginKind kind : {MarginKind::Amplitude, MarginKind::Frequency})
    for (Axis axis : {Axis::X, Axis::Y})
      for (ControllerKind ctrl : {ControllerKind::Contingency, ControllerKind::Regular})
        jobs.push_back(MarginJob{"paper", c.margins.paper_steps, TailMode::Hold, kind, axis, ctrl});
  s.stop_margins.resize(jobs.size());
  parallel_for(static_cast<int>(jobs.size()), c.margins.workers, [&](int i) {
    s.stop_margins[static_cast<std::size_t>(i)] = run_margin_job(stop, jobs[static_cast<std::size_t>(i)]);
  });
  s.check_s = seconds_since(t0);
}

// 4b. The certified start: Table II (paper protocol) and the scenarios with start.policy = wait, the
// certificate's curves and their figure.
void run_certified(const SimConfig& c, const ReportOptions& o, Study& s, std::FILE* progress) {
  const auto t0 = Clock::now();
  s.certified = run_certified_study(c, c.margins.workers);
  s.curves = start_certificate_curves(c);
  write_start_certificate_csv(o.out_dir + "/start_certificate.csv", s.curves);
  const std::string plots_dir = o.plots_dir.empty() ? default_plots_dir() : o.plots_dir;
  s.cert_plot_cmd = cmpc::tools::shell_quote(o.python) + " " +
                    cmpc::tools::shell_quote(plots_dir + "/start_certificate_figure.py") + " --csv " +
                    cmpc::tools::shell_quote(o.out_dir + "/start_certificate.csv") + " --t-init " + g4(c.gait.T_init) +
                    " --out " + cmpc::tools::shell_quote(o.out_dir + "/figures/start_certificate.png");
  if (o.plots) {
    if (progress) std::fprintf(progress, "report: figure: %s\n", s.cert_plot_cmd.c_str());
    s.cert_plot_status = std::system(s.cert_plot_cmd.c_str());
  }
  s.cert_s = seconds_since(t0);
}

// 5. The sensitivity study, if `cmpc-sim sensitivity` wrote one.
void load_sensitivity(const SimConfig& c, const ReportOptions& o, Study& s) {
  const std::string dir = o.sensitivity_dir.empty() ? o.out_dir + "/sensitivity" : o.sensitivity_dir;
  s.sensitivity_csv = dir + "/sensitivity.csv";
  if (!fs::exists(s.sensitivity_csv)) {
    s.sensitivity_note = "not found: `" + s.sensitivity_csv + "`";
    return;
  }
  try {
    s.sensitivity = read_sensitivity_csv(s.sensitivity_csv, c.margins);
    // Its config_used.toml against this report's, ignoring the keys the study itself varies.
    std::ifstream f(dir + "/config_used.toml");
    std::stringstream text;
    text << f.rdbuf();
    std::string theirs = text.str();
    theirs = theirs.substr(std::min(theirs.size(), theirs.find('\n') + 1));
    if (!f || theirs != to_toml(c))
      s.sensitivity_config_note = "its `config_used.toml` differs from this report's configuration";
    std::error_code ec;
    const fs::path rel = fs::relative(fs::path(dir) / "sensitivity.png", fs::path(o.out_dir), ec);
    s.sensitivity_figure = ec ? dir + "/sensitivity.png" : rel.string();
  } catch (const std::exception& e) {
    s.sensitivity_note = std::string("unreadable: ") + e.what();
  }
}

// 6. Figures.
void make_figures(const SimConfig& c, const ReportOptions& o, Study& s, std::FILE* progress) {
  const auto t0 = Clock::now();
  const std::string plots_dir = o.plots_dir.empty() ? default_plots_dir() : o.plots_dir;
  const std::string& out = o.out_dir;
  s.plot_cmd = cmpc::tools::shell_quote(o.python) + " " + cmpc::tools::shell_quote(plots_dir + "/make_figures.py") + " --runs " +
               cmpc::tools::shell_quote(out + "/runs/" + to_string(c.tail)) + " --map " + cmpc::tools::shell_quote(out + "/margin_map.csv") +
               " --limits " + cmpc::tools::shell_quote(out + "/initial_limit.csv") + " --out " + cmpc::tools::shell_quote(out + "/figures") +
               " --plan-sine " + g4(c.report.plan_at_sine) + " --plan-random " + g4(c.report.plan_at_random);
  if (o.plots) {
    if (progress) std::fprintf(progress, "report: figures: %s\n", s.plot_cmd.c_str());
    s.plot_status = std::system(s.plot_cmd.c_str());
  }
  s.fig_s = seconds_since(t0);
}

// ---------------------------------------------------------------------------------------------
// Sections of report.md.

void section_header(std::ostream& md, const SimConfig& c, const ReportOptions& o) {
  md << "# CMPC (C1) vs intrinsically stable MPC (C2) on a moving surface: simulation study\n\n";
  md << "Generated by `cmpc-sim report`. Every number below was measured by this run, except the paper's own "
        "Table II values, which are quoted from `../shared/paper/cmpc-bipedal-moving-surface.tex` (Table II, "
        "\"Calculated stable walking gait margin\"). Nothing is tuned.\n\n";
  md << "## How it was produced\n\n```sh\n" << o.command_line << "\n```\n\n";
  md << "Config file: `" << (o.config_file.empty() ? "(built-in defaults)" : o.config_file)
     << "`; the effective configuration (file and `--set`, every key) is `config_used.toml`, reproduced at the end. ";
  md << "Horizon N = " << c.N << ", T_c = " << c.T_c << " s, dt = " << g4(c.dt()) << " s, n = " << c.n
     << ", plant RK4 with " << c.substeps << " sub-steps per tick. Figures use tail `" << to_string(c.tail)
     << "`; outcomes are given for both tails.\n\n";
  md << "Single scenario runs can be repeated with e.g.\n\n```sh\ncmpc-sim run --config "
     << (o.config_file.empty() ? "config/paper.toml" : o.config_file) << " --set scenario.kind=sine --set horizon.tail="
     << to_string(c.tail) << " --plan-at " << g4(c.report.plan_at_sine) << " --out out/sine\n```\n\n";
}

std::string cell_value(const MarginJobResult* r) {
  if (!r) return "-";
  const auto& s = r->result;
  if (s.no_failure_in_grid()) return ">= " + g4(r->grid.value(r->grid.count - 1));
  const std::string when = "t = " + f2(s.first_fail_time) + " s";
  if (!s.margin) return "none (" + when + ")";
  return "**" + g4(*s.margin) + "** (" + when + ")";
}

// The acceleration amplitude of a margin-scenario value: itself, or A (2 pi f)^2 for a frequency.
double acc_of(const SimConfig& c, MarginKind kind, double v) {
  return kind == MarginKind::Amplitude ? v : c.margins.frequency_A * (kTwoPi * v) * (kTwoPi * v);
}
// The frequency at which A (2 pi f)^2 reaches acc.
double freq_of_acc(const SimConfig& c, double acc) { return std::sqrt(acc / c.margins.frequency_A) / kTwoPi; }

// The closest variant of the sensitivity study to the paper's value of one cell.
std::string closest_variant(const Study& s, MarginKind kind, Axis axis, ControllerKind ctrl, double paper) {
  if (!s.sensitivity) return "";
  const SensitivityCell* best = nullptr;
  for (const auto& cell : s.sensitivity->cells) {
    if (cell.kind != kind || cell.axis != axis || cell.controller != ctrl) continue;
    if (!best || std::fabs(cell.value() - paper) < std::fabs(best->value() - paper)) best = &cell;
  }
  if (!best) return "";
  const auto& v = best->variant;
  return " Sensitivity study: the closest of its variants to the paper is " + g3(best->value()) + " (T_init = " +
         g3(v.T_init) + " s, init_region " + (v.region == InitRegion::Hull ? "hull" : "moving") + ", tail " +
         to_string(v.tail) + ", start offset " + g3(v.offset) + " s).";
}

// One sentence on one reproduced cell vs the paper, from the run's own evidence.
std::string explain(const SimConfig& c, const Study& s, const MarginJobResult& r, double paper) {
  const MarginJob& j = r.job;
  const auto& res = r.result;
  const bool amp = j.kind == MarginKind::Amplitude;
  const char* unit = amp ? " m/s^2" : " Hz";
  std::ostringstream e;
  e << j.protocol << "/" << to_string(j.tail) << ": ";
  if (res.no_failure_in_grid()) {
    e << "no failure up to the grid's limit " << g4(r.grid.value(r.grid.count - 1)) << unit << ".";
    return e.str();
  }
  const Undisturbed* u = find_undisturbed(s, j.protocol, j.tail, j.axis, j.controller);
  if (!res.margin && u && !u->outcome.passed) {
    e << "no margin at all: the undisturbed walk (amplitude 0, bounds [0, 0]) already fails at t = "
      << f2(u->outcome.fail_time) << " s (" << gait_phase_text(c, u->outcome.fail_time) << ")"
      << (j.tail == TailMode::Truncated
              ? ". With the truncated tail sum A_i = 1 - e^{-omega T_c} < 1, so the stability constraint is not "
                "translation invariant (contract section 4) and its ZMP bias grows with the distance walked "
                "along x until the box cannot absorb it"
              : "")
      << "; the paper's " << g3(paper) << unit << " cannot be compared.";
    return e.str();
  }
  const double margin = res.margin ? *res.margin : 0.0;
  const double diff = paper > 0 ? (margin - paper) / paper * 100.0 : 0.0;
  e << g4(margin) << " vs the paper's " << g3(paper) << " (" << (diff >= 0 ? "+" : "") << f2(diff, "%.0f") << " %). ";
  const InitialLimit* lim = find_limit(s, j.axis, j.tail);
  if (res.first_fail_time == 0.0 && j.controller == ControllerKind::Contingency && lim && lim->limit) {
    const double acc = acc_of(c, j.kind, *res.first_fail);
    e << "C1 fails at its first tick (t = 0) at " << g4(*res.first_fail) << unit
      << (amp ? "" : " (acceleration amplitude " + g4(acc) + " m/s^2)") << ": above the t = 0 limit A* = "
      << g4(*lim->limit) << " m/s^2" << (amp ? "" : " (f* = " + g4(freq_of_acc(c, *lim->limit)) + " Hz at A = " + g3(c.margins.frequency_A * 100) + " cm)")
      << " set by the hull initial stance and T_init = " << g3(c.gait.T_init)
      << " s (see below): nothing later in the walk can undo a failure at the first tick";
    if (paper > margin)
      e << "; the paper's value lies above that limit, so under the paper's stated parameters and the contract's "
           "initial stance it is unreachable";
    e << ".";
    return e.str();
  }
  if (res.first_fail_time == 0.0) {
    e << "fails at its first tick (t = 0).";
    return e.str();
  }
  const double tf = res.first_fail_time;
  e << "A walking failure: " << g4(*res.first_fail) << unit << " first makes the QP infeasible at t = " << f2(tf)
    << " s (" << gait_phase_text(c, tf) << ")";
  if (u && !u->outcome.passed) e << "; the undisturbed walk itself fails at t = " << f2(u->outcome.fail_time) << " s";
  e << ".";
  return e.str();
}

void section_table2_vs_paper(std::ostream& md, const SimConfig& c, const Study& s) {
  md << "## Table II: the paper beside the reproduction\n\n";
  md << "Each reproduced cell: margin (time of the first infeasible tick of the first failing value); *none*: the "
        "grid's first value already fails. Protocols: paper (steps = "
     << c.margins.paper_steps << ", a run of " << g3(c.gait.T_init + c.margins.paper_steps * (c.gait.T_ss + c.gait.T_ds))
     << " s) and sustained (steps = " << c.margins.sustained_steps << "). Tail hold is the contract's default, "
        "truncated the paper's literal eq. 9.\n\n";
  md << "| cell | paper | paper / hold | paper / truncated | sustained / hold | sustained / truncated | paper / hold, "
        "plan stops | paper / hold, certified start | paper / truncated, certified start |\n"
        "|---|---|---|---|---|---|---|---|---|\n";
  for (MarginKind kind : {MarginKind::Amplitude, MarginKind::Frequency})
    for (Axis axis : {Axis::X, Axis::Y})
      for (ControllerKind ctrl : {ControllerKind::Contingency, ControllerKind::Regular}) {
        md << "| " << (kind == MarginKind::Amplitude ? "amplitude (m/s^2)" : "frequency (Hz)") << " " << axis_name(axis)
           << " " << controller_label(ctrl) << " | " << g3(paper_table2(kind, axis, ctrl)) << " |";
        for (const char* protocol : {"paper", "sustained"})
          for (TailMode tail : {TailMode::Hold, TailMode::Truncated})
            md << " " << cell_value(find_margin(s, protocol, tail, kind, axis, ctrl)) << " |";
        const MarginJobResult* stop = nullptr;
        for (const auto& r : s.stop_margins)
          if (r.job.kind == kind && r.job.axis == axis && r.job.controller == ctrl) stop = &r;
        md << " " << cell_value(stop) << " |";
        for (TailMode tail : {TailMode::Hold, TailMode::Truncated})
          md << " " << cell_value(find_certified(s, tail, kind, axis, ctrl)) << " |";
        md << "\n";
      }
  const double paper_run = c.gait.T_init + c.margins.paper_steps * (c.gait.T_ss + c.gait.T_ds);
  md << "\nThe last two columns start with the certificate (contract section 11, `start.policy = wait`, one "
        "`start.max_wait = "
     << g3(s.certified.max_wait)
     << " s` for every cell): each run first extends its initial double stance until core's start certificate "
        "says tick 0 carries that run's bounds; see \"The certified start\" below.\n";
  md << "\n### Every difference, cell by cell\n\n"
        "Common to every walking failure below: the contract's failure test is the first tick whose QP is "
        "infeasible by the closed form (section 8), the earliest possible verdict; the paper stops \"until the robot "
        "cannot maintain the stable walking gaits\", which may come later: the test alone can only make a reproduced "
        "margin lower than the paper's, so one above it (C2 on y) must come from the other unstated choices. The "
        "timing of that tick within the gait is what the initial stance "
        "(T_init) and the disturbance's phase change (sensitivity study). The plan that continues (contract section "
        "5) matters for almost every tick: a run of the paper protocol lasts "
     << g3(paper_run) << " s, so every tick after t = " << g3(std::max(0.0, paper_run - c.T_c))
     << " s has a horizon of T_c = " << g3(c.T_c)
     << " s reaching past the simulated steps. The last column measures the alternative, a plan that stops after "
        "the simulated steps (`gait.plan_end = stop`, the two final feet's box for ever).\n\n";
  for (MarginKind kind : {MarginKind::Amplitude, MarginKind::Frequency})
    for (Axis axis : {Axis::X, Axis::Y})
      for (ControllerKind ctrl : {ControllerKind::Contingency, ControllerKind::Regular}) {
        const double paper = paper_table2(kind, axis, ctrl);
        md << "- **" << to_string(kind) << " " << axis_name(axis) << " " << controller_label(ctrl) << "** (paper " << g3(paper)
           << "):";
        for (const char* protocol : {"paper", "sustained"})
          for (TailMode tail : {TailMode::Hold, TailMode::Truncated})
            if (const MarginJobResult* r = find_margin(s, protocol, tail, kind, axis, ctrl))
              md << "\n  - " << explain(c, s, *r, paper);
        for (const auto& r : s.stop_margins)
          if (r.job.kind == kind && r.job.axis == axis && r.job.controller == ctrl && r.result.margin) {
            const MarginJobResult* cont = find_margin(s, "paper", TailMode::Hold, kind, axis, ctrl);
            const double v = *r.result.margin;
            const double vc = cont && cont->result.margin ? *cont->result.margin : 0.0;
            md << "\n  - plan that stops (paper/hold, `gait.plan_end = stop`): " << g4(v) << ", "
               << (std::fabs(v - paper) < std::fabs(vc - paper)
                       ? "closer to the paper than"
                       : (std::fabs(v - paper) > std::fabs(vc - paper) ? "further from the paper than" : "as far from the paper as"))
               << " the continuing plan's " << g4(vc) << ".";
          }
        const std::string cv = closest_variant(s, kind, axis, ctrl, paper);
        if (!cv.empty()) md << "\n  -" << cv;
        md << "\n";
      }
  md << "\nWhat the paper leaves open and the contract fixes (each moves cells above): the initial double stance "
        "(hull-shaped box, T_init = "
     << g3(c.gait.T_init)
     << " s, contract section 5), the tail of the stability constraint (section 4), a footstep plan that continues "
        "past the simulated steps (section 5), and the failure test, the closed-form infeasibility of the tick's QP "
        "(section 8), where the paper says only \"until the robot cannot maintain the stable walking gaits\". The "
        "sensitivity study below measures how far the first, the second and the disturbance's phase move each cell.\n\n";
}

void section_initial_limit(std::ostream& md, const SimConfig& c, const Study& s) {
  md << "## The t = 0 feasibility limit of C1\n\n";
  md << "At t = 0 of the margin scenario the COM rests at the origin of S, so xi_0 = 0, and the measured "
        "acceleration is a_0 = 0 for every f (x_s = A sin(2 pi f t) starts at rest in acceleration), while the "
        "controller's bounds are +-A_a with A_a = A (2 pi f)^2. The tick-0 QP therefore depends on A_a alone, and so "
        "does its feasibility: a horizontal line on the margin map.\n\n";
  md << "**Derivation.** The envelope of contract section 3 with a_0 = 0 is a_u(tau) = min(j_max tau, A_a), a_l(tau) "
        "= max(j_min tau, -A_a). With the hold tail its b (section 4, core's `envelope_integral`) is, for A_a <= "
        "j_max T_c,\n\n"
        "    b_u = (1/w) int_0^t* e^{-w tau} j_max tau dtau + (A_a/w) int_t*^inf e^{-w tau} dtau = (j_max / w^3) (1 - "
        "e^{-w A_a / j_max}),   t* = A_a / j_max,\n\n"
        "and b_l = -(|j_min| / w^3)(1 - e^{-w A_a / |j_min|}). The closed-form feasibility of C1 (section 8, "
        "`check_feasibility`) with the first n elements shared, L = sum_i A_i lo_i, H = sum_i A_i hi_i and W = "
        "sum_{i>=n} A_i (hi_i - lo_i) over the tick-0 boxes, is\n\n"
        "    b_u <= xi_0 - L,    -b_l <= H - xi_0,    b_u - b_l <= W.\n\n"
        "Each left side grows with A_a, so each condition b <= c gives\n\n"
        "    A* = -(j / w) ln(1 - w^3 c / j)   (with j = j_max = |j_min| and c = W/2 for the third),\n\n"
        "or no limit when w^3 c / j >= 1 - e^{-w T_c}, the largest b any amplitude can produce (the ramp then "
        "never reaches its cap in the horizon). With the truncated tail b_u = (j_max / w^3)(1 - e^{-w A_a/j_max}) - "
        "A_a e^{-w T_c} / w^2 has no elementary inverse; A* is found by bisection on core's `envelope_integral`. "
        "C2 has no such limit: its b = a_0 / w^2 = 0 at t = 0.\n\n";
  md << "Computed with the code's own functions (core's start certificate, `core/include/cmpc/start_certificate.hpp`, "
        "contract section 11: the tick-0 boxes for L, H, W, `envelope_integral` for b, the logarithm and the bisection; "
        "called by `initial_amplitude_limit` in `tools/sim/src/margins.cpp`; data `initial_limit.csv`); "
        "`tests/sim/test_initial_limit.cpp` checks that the logarithm equals the bisection, that core's "
        "`check_feasibility` of the tick-0 QP flips across A*, and that a closed-loop run fails at t = 0 just above A* "
        "at several f.\n\n";
  md << "| axis | tail | w (rad/s) | j_max (m/s^3) | L (mm) | H (mm) | W (mm) | binding | A* bisection (m/s^2) | A* "
        "logarithm (m/s^2) | A* as f at A = "
     << g3(c.margins.frequency_A * 100) << " cm (Hz) |\n|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& l : s.limits) {
    md << "| " << axis_name(l.axis) << " | " << to_string(l.tail) << " | " << g4(l.omega) << " | " << g3(l.j_max) << " | "
       << f2(l.L * 1000, "%.3f") << " | " << f2(l.H * 1000, "%.3f") << " | " << f2(l.W * 1000, "%.3f") << " | "
       << (l.limit ? l.binding : "-") << " | " << (l.limit ? f2(*l.limit, "%.6f") : std::string("none")) << " | "
       << (l.formula_limit ? f2(*l.formula_limit, "%.6f") : std::string(l.tail == TailMode::Hold && l.limit ? "-" : "n/a"))
       << " | " << (l.limit ? f2(freq_of_acc(c, *l.limit), "%.3f") : std::string("-")) << " |\n";
  }
  // The limit against the initial double stance: no simulation, so cheap for the whole grid.
  md << "\nThe limit against the initial double stance T_init (x, both tails; *cannot start*: even the undisturbed "
        "tick 0 is infeasible, L > xi_0, for C1 and C2 alike since C2 needs xi_0 in [L, H]):\n\n"
        "| T_init (s) | L hold (mm) | A* hold (m/s^2) | A* truncated (m/s^2) |\n|---|---|---|---|\n";
  for (int i = 1; i <= 10; ++i) {
    SimConfig ci = c;
    ci.gait.T_init = 0.1 * i;
    const InitialLimit h = initial_amplitude_limit(ci, Axis::X, TailMode::Hold);
    const InitialLimit t = initial_amplitude_limit(ci, Axis::X, TailMode::Truncated);
    auto text = [](const InitialLimit& l) {
      if (!l.feasible_at_zero) return std::string("cannot start");
      return l.limit ? f2(*l.limit, "%.4f") : std::string("none (every amplitude feasible at t = 0)");
    };
    md << "| " << g3(ci.gait.T_init) << " | " << f2(h.L * 1000, "%.3f") << " | " << text(h) << " | " << text(t) << " |\n";
  }
  const InitialLimit* x = find_limit(s, Axis::X, TailMode::Hold);
  if (x && x->limit) {
    const double w3 = x->omega * x->omega * x->omega;
    const double c_bind = std::string(x->binding) == "upper" ? x->c_upper
                          : std::string(x->binding) == "lower" ? x->c_lower
                                                               : 0.5 * x->c_width;
    const double j_free = w3 * c_bind / -std::expm1(-x->omega * c.T_c);
    md << "\nOn x with the hold tail the binding condition is `" << x->binding << "`: the upper branch plans for the "
       << "surface accelerating at j_max up to a_max, which pushes the DCM target forward by b_u, and the boxes "
          "ahead can pull the ZMP back by at most xi_0 - L = "
       << f2(c_bind * 1000, "%.3f")
       << " mm of DCM: the plan walks forward, so the boxes that weigh most (the first ones) barely reach behind "
          "the COM. Every acceleration amplitude above A* = "
       << f2(*x->limit, "%.4f") << " m/s^2 is infeasible at t = 0 whatever its frequency (the whole dark band of the "
          "C1 x map above the dashed line).\n\n";
    md << "**For a user choosing bounds.** `a_max` is not a harmless safety factor for C1: it is a promise that the "
          "surface may accelerate that far within the horizon, and C1 must have a plan for it from the first tick. "
          "Over-estimating it makes C1 infeasible before the robot moves. With this gait (T_init = "
       << g3(c.gait.T_init) << " s) keep a_max <= A* = " << f2(*x->limit, "%.4f")
       << " m/s^2 on x, or lower the jerk bound: b_u never exceeds (j_max / w^3)(1 - e^{-w T_c}), so j_max <= w^3 c / (1 - "
          "e^{-w T_c}) = "
       << f2(j_free, "%.3f")
       << " m/s^3 removes the t = 0 limit for every a_max; or lengthen the initial double stance (T_init), which "
          "moves weight onto the initial box and lowers L (the sensitivity study shows by how much). The limit "
          "depends on the start state too: it is xi_0 - L, so a robot that starts with its DCM ahead has more room.\n\n";
  }
}

// The start certificate's line for a run of the margin scenario at grid value v of `r`'s search.
StartDecision margin_start(const SimConfig& c, const MarginJobResult& r, double v) {
  SimConfig w = c;
  w.start.policy = StartPolicy::Wait;
  const double wa = kTwoPi * c.margins.amplitude_f;
  const SimConfig run = r.job.kind == MarginKind::Amplitude
                            ? margin_run_config(w, r.job.steps, r.job.tail, r.job.axis, v / (wa * wa), c.margins.amplitude_f)
                            : margin_run_config(w, r.job.steps, r.job.tail, r.job.axis, c.margins.frequency_A, v);
  return decide_start(run);
}

std::string limit_text(const BoundLimit<double>& l) {
  if (l.kind == LimitKind::Unlimited) return "every value";
  if (l.kind == LimitKind::None) return std::string("none (") + to_string(l.binding) + ")";
  return f2(l.value, "%.4f");
}

std::string wait_text(const StartWait<double>& w) {
  if (w.kind == WaitKind::Ready) return "0 (ready)";
  if (w.kind == WaitKind::Wait) return f2(w.seconds, "%.2f") + " s (T_init " + f2(w.T_init, "%.2f") + " s)";
  return std::string("impossible (") + to_string(w.reason) + ", " + to_string(w.binding) + ")";
}

std::string run_text(const SimConfig& walked, const AxisRunResult* a) {
  if (!a) return "-";
  if (a->start_refused) return "refused at the start";
  if (!a->failed) return "feasible at every tick";
  return "fails at t = " + f2(a->fail_time) + " s (" + gait_phase_text(walked, a->fail_time) + ")";
}

bool walks(const CertifiedScenario& sc, ControllerKind id) {
  for (const auto& a : sc.runs)
    if (a.controller == id && a.failed) return false;
  return true;
}

// The earliest failure of a controller over both axes (-1: none).
double first_fail(const CertifiedScenario& sc, ControllerKind id) {
  double t = -1.0;
  for (const auto& a : sc.runs)
    if (a.controller == id && a.failed && (t < 0 || a.fail_time < t)) t = a.fail_time;
  return t;
}

void certified_table(std::ostream& md, const SimConfig& c, const Study& s) {
  const CertifiedStudy& cs = s.certified;
  md << "## The certified start (contract section 11)\n\n";
  md << "Core's start certificate (`core/include/cmpc/start_certificate.hpp`) decides, before the first tick, what "
        "C1's tick-0 QP carries from the start state and how much longer the initial double stance must be to carry "
        "the bounds it was given. Here every run of this section uses one policy, `start.policy = wait`, and one "
        "`start.max_wait = "
     << g3(cs.max_wait)
     << " s`, never tuned per cell: the walk's initial double stance becomes T_init + the certified wait (whole "
        "ticks), the disturbance runs on its own clock from t = 0, and C2 walks the same extended plan (one gait for "
        "both controllers; C1 is the one with a contingency to certify). `start.policy = none` (the default) is the "
        "stated-T_init reproduction above.\n\n";
  md << "**The certificate for the paper's scenario bounds** (start at rest at the origin, a_0 = 0, T_init = "
     << g3(c.gait.T_init) << " s; data beside in `start_certificate.csv`):\n\n";
  md << "| scenario | tail | axis | bounds [a_min, a_max] (m/s^2) | largest a_max | smallest a_min | largest A of [-A, A] "
        "| binding | wait for these bounds |\n|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& sc : cs.scenarios)
    for (Axis axis : {Axis::X, Axis::Y}) {
      const AxisStartCertificate<double>& ce = sc.decision.cert[axis == Axis::X ? 0 : 1];
      const AxisRunResult* a = sc.find(ControllerKind::Contingency, axis);
      md << "| " << to_string(sc.kind) << " | " << to_string(sc.tail) << " | " << axis_name(axis) << " | ["
         << (a ? g3(a->bounds.a_min) : "?") << ", " << (a ? g3(a->bounds.a_max) : "?") << "] | " << limit_text(ce.a_max)
         << " | " << limit_text(ce.a_min) << " | " << limit_text(ce.amplitude) << " | "
         << (ce.verdict.feasible ? "- (feasible)" : to_string(ce.verdict.binding)) << " | " << wait_text(ce.wait)
         << " |\n";
    }
}

void certified_runs(std::ostream& md, const SimConfig& c, const Study& s) {
  const CertifiedStudy& cs = s.certified;
  md << "\n**The paper's scenarios with the certified start:**\n\n| scenario | tail | start | C1 x | C1 y | C2 x | C2 y "
        "|\n|---|---|---|---|---|---|---|\n";
  for (const auto& sc : cs.scenarios) {
    md << "| " << to_string(sc.kind) << " | " << to_string(sc.tail) << " | " << sc.decision.text << " |";
    for (ControllerKind id : {ControllerKind::Contingency, ControllerKind::Regular})
      for (Axis axis : {Axis::X, Axis::Y}) md << " " << run_text(sc.walked, sc.find(id, axis)) << " |";
    md << "\n";
  }
  md << "\n**Table II with the certified start, cell by cell** (protocol paper; the wait is that of the run of the "
        "first failing value):\n\n";
  for (MarginKind kind : {MarginKind::Amplitude, MarginKind::Frequency})
    for (Axis axis : {Axis::X, Axis::Y})
      for (ControllerKind ctrl : {ControllerKind::Contingency, ControllerKind::Regular}) {
        md << "- **" << to_string(kind) << " " << axis_name(axis) << " " << controller_label(ctrl) << "** (paper "
           << g3(paper_table2(kind, axis, ctrl)) << "):";
        for (TailMode tail : {TailMode::Hold, TailMode::Truncated}) {
          const MarginJobResult* r = find_certified(s, tail, kind, axis, ctrl);
          const MarginJobResult* plain = find_margin(s, "paper", tail, kind, axis, ctrl);
          if (!r) continue;
          md << " " << to_string(tail) << ": " << cell_value(r) << " (stated T_init: " << cell_value(plain) << ")";
          if (r->result.first_fail) {
            const StartDecision d = margin_start(c, *r, *r->result.first_fail);
            md << ", the first failing value's start: " << d.text;
          }
          md << ";";
        }
        md << "\n";
      }
}

void certified_claims(std::ostream& md, const Study& s) {
  md << "\n**The paper's claims re-checked with the certified start.**\n\n";
  {
    int c1_more = 0, total = 0;
    std::ostringstream ev;
    for (TailMode tail : {TailMode::Hold, TailMode::Truncated})
      for (Axis axis : {Axis::X, Axis::Y}) {
        const auto* a = find_certified(s, tail, MarginKind::Amplitude, axis, ControllerKind::Contingency);
        const auto* b = find_certified(s, tail, MarginKind::Amplitude, axis, ControllerKind::Regular);
        if (!a || !b) continue;
        const double va = a->result.margin.value_or(0.0), vb = b->result.margin.value_or(0.0);
        ++total;
        c1_more += va > vb ? 1 : 0;
        ev << " " << to_string(tail) << " " << axis_name(axis) << ": " << g3(va) << " vs " << g3(vb) << ";";
      }
    md << "- \"C1 stabilises larger amplitudes than C2\": with the certified start C1 > C2 in " << c1_more << " of "
       << total << " tail/axis cells of the paper protocol (C1 vs C2, m/s^2):" << ev.str() << "\n";
  }
  for (ScenarioKind kind : {ScenarioKind::Random, ScenarioKind::Sine}) {
    const bool random = kind == ScenarioKind::Random;
    int tails = 0, c1_ok = 0, c2_ok = 0;
    std::ostringstream ev;
    for (TailMode tail : {TailMode::Hold, TailMode::Truncated}) {
      const CertifiedScenario* sc = find_certified_scenario(s, tail, kind);
      if (!sc) continue;
      ++tails;
      const bool w1 = walks(*sc, ControllerKind::Contingency);
      const double t2 = first_fail(*sc, ControllerKind::Regular);
      const bool claim2 = t2 >= 0 && (!random || gait_step(sc->walked, t2) == 3);
      c1_ok += w1 ? 1 : 0;
      c2_ok += claim2 ? 1 : 0;
      const double t1 = first_fail(*sc, ControllerKind::Contingency);
      ev << " tail " << to_string(tail) << " (" << sc->decision.text << "): C1 "
         << (w1 ? "keeps walking" : "fails at t = " + f2(t1) + " s (" + gait_phase_text(sc->walked, t1) + ")") << ", C2 "
         << (t2 < 0 ? "keeps walking" : "fails at t = " + f2(t2) + " s (" + gait_phase_text(sc->walked, t2) + ")") << ";";
    }
    md << "- " << (random ? "\"Under the random disturbance C1 kept walking while C2 stabilised only the first two steps "
                            "and then fell\""
                          : "\"Under the sinusoidal disturbance C1 handled the gait while C2 failed\"")
       << ": **" << (tails > 0 && c1_ok == tails && c2_ok == tails ? "holds" : "does not hold")
       << "** with the certified start: C1 keeps walking in " << c1_ok << " of " << tails << " tails, C2 "
       << (random ? "first fails in step 3" : "fails") << " in " << c2_ok << " of " << tails << "." << ev.str()
       << "\n";
  }
}

void certified_figure(std::ostream& md, const Study& s) {
  const CertifiedStudy& cs = s.certified;
  md << "\n**The certificate against T_init and the start state** (symmetric bounds [-A, A], a_0 = 0, the paper's "
        "jerk bounds; dotted: the paper's bounds):\n\n";
  if (s.cert_plot_status == 0)
    md << "![start certificate](figures/start_certificate.png)\n\n";
  else
    md << "**The figure was not produced** ("
       << (s.cert_plot_cmd.empty() || s.cert_plot_status == -1 ? "--no-plots" : "`" + s.cert_plot_cmd + "` failed")
       << "); its data is `start_certificate.csv`.\n\n";
  // The shortest T_init that certifies the paper's random bounds on x: the first point of the curve.
  for (TailMode tail : {TailMode::Hold, TailMode::Truncated})
    for (const auto& sc : cs.scenarios)
      if (sc.tail == tail && sc.kind == ScenarioKind::Random) {
        const AxisStartCertificate<double>& ce = sc.decision.cert[0];
        md << "Tail " << to_string(tail) << ", x, random bounds: " << wait_text(ce.wait) << ". ";
      }
  md << "The wait is the extra double stance the certificate asks for before the first step; the curves show that on "
        "x the certifiable amplitude grows with T_init until the whole horizon lies in the initial stance, and that a "
        "start DCM ahead of the feet's centre (xi_0 > 0) leaves the upper condition more room.\n\n";
}

// The start certificate's section: what it certifies, the runs with it, the claims, the figure.
void section_certified_start(std::ostream& md, const SimConfig& c, const Study& s) {
  certified_table(md, c, s);
  certified_runs(md, c, s);
  certified_claims(md, s);
  certified_figure(md, s);
}

void section_claims(std::ostream& md, const SimConfig& c, const Study& s) {
  md << "## The paper's qualitative claims, one by one\n\n";
  // 1. C1 stabilises larger amplitudes than C2.
  {
    int c1_more = 0, equal = 0, c2_more = 0, total = 0;
    std::ostringstream ev;
    for (const char* protocol : {"paper", "sustained"})
      for (TailMode tail : {TailMode::Hold, TailMode::Truncated})
        for (Axis axis : {Axis::X, Axis::Y}) {
          const auto* a = find_margin(s, protocol, tail, MarginKind::Amplitude, axis, ControllerKind::Contingency);
          const auto* b = find_margin(s, protocol, tail, MarginKind::Amplitude, axis, ControllerKind::Regular);
          if (!a || !b) continue;
          const double va = a->result.margin.value_or(0.0), vb = b->result.margin.value_or(0.0);
          ++total;
          (va > vb ? c1_more : (va == vb ? equal : c2_more))++;
          ev << " " << protocol << "/" << to_string(tail) << " " << axis_name(axis) << ": " << g3(va) << " vs "
             << g3(vb) << ";";
        }
    md << "1. **\"C1 stabilises larger amplitudes than C2\"** (Table II, amplitude row). Verdict: **"
       << (c1_more == total ? "holds" : (c1_more > 0 ? "holds where both have a margin" : "does not hold"))
       << "** in Table II: C1 > C2 in " << c1_more << " of " << total << " protocol/tail/axis cells, equal in " << equal
       << ", smaller in " << c2_more << " (a cell without a margin counts as 0). Evidence (C1 vs C2, m/s^2):"
       << ev.str() << " The C1 x margin is the t = 0 limit, not a walking failure, so C1's advantage on x is bounded "
          "by the initial stance, not by the controller.";
    if (s.sensitivity) {
      int more = 0, same = 0, less = 0;
      for (const auto& a : s.sensitivity->cells) {
        if (a.kind != MarginKind::Amplitude || a.controller != ControllerKind::Contingency) continue;
        for (const auto& b : s.sensitivity->cells)
          if (b.kind == a.kind && b.axis == a.axis && b.controller == ControllerKind::Regular &&
              b.variant.T_init == a.variant.T_init && b.variant.region == a.variant.region &&
              b.variant.tail == a.variant.tail && b.variant.offset == a.variant.offset) {
            (a.value() > b.value() ? more : (a.value() == b.value() ? same : less))++;
          }
      }
      md << " Over the sensitivity study's variants (both axes): C1 > C2 in " << more << ", equal in " << same
         << " (mostly both 0), C1 < C2 in " << less << ".";
    }
    md << "\n";
  }
  // 2. Frequency difference "not significant".
  {
    std::ostringstream ev;
    for (Axis axis : {Axis::X, Axis::Y}) {
      const double p1 = paper_table2(MarginKind::Frequency, axis, ControllerKind::Contingency),
                   p2 = paper_table2(MarginKind::Frequency, axis, ControllerKind::Regular);
      const double a1 = paper_table2(MarginKind::Amplitude, axis, ControllerKind::Contingency),
                   a2 = paper_table2(MarginKind::Amplitude, axis, ControllerKind::Regular);
      ev << " paper " << axis_name(axis) << ": frequency ratio C1/C2 " << f2(p1 / p2) << " (acceleration ratio "
         << f2((p1 / p2) * (p1 / p2)) << ") vs amplitude ratio " << f2(a1 / a2) << ";";
    }
    for (TailMode tail : {TailMode::Hold, TailMode::Truncated})
      for (Axis axis : {Axis::X, Axis::Y}) {
        const auto* f1 = find_margin(s, "paper", tail, MarginKind::Frequency, axis, ControllerKind::Contingency);
        const auto* f2r = find_margin(s, "paper", tail, MarginKind::Frequency, axis, ControllerKind::Regular);
        const auto* a1 = find_margin(s, "paper", tail, MarginKind::Amplitude, axis, ControllerKind::Contingency);
        const auto* a2 = find_margin(s, "paper", tail, MarginKind::Amplitude, axis, ControllerKind::Regular);
        if (!f1 || !f2r || !a1 || !a2 || !f1->result.margin || !f2r->result.margin || !a1->result.margin ||
            !a2->result.margin) {
          ev << " reproduced " << to_string(tail) << " " << axis_name(axis) << ": no margin to compare;";
          continue;
        }
        const double r = *f1->result.margin / *f2r->result.margin;
        ev << " reproduced " << to_string(tail) << " " << axis_name(axis) << ": frequency ratio " << f2(r)
           << " (acceleration ratio " << f2(r * r) << ") vs amplitude ratio "
           << f2(*a1->result.margin / *a2->result.margin) << ";";
      }
    md << "2. **\"The difference in disturbance frequency was not significant\"**. Verdict: **does not hold as a "
          "property of the controllers**. At fixed A the acceleration amplitude is A (2 pi f)^2, so a frequency "
          "margin ratio r is an acceleration ratio r^2: the frequency search measures the same failure on a "
          "square-root scale, which compresses the difference. Evidence:"
       << ev.str()
       << " In the paper's own table C1's frequency margin exceeds C2's by "
       << f2((paper_table2(MarginKind::Frequency, Axis::X, ControllerKind::Contingency) /
                  paper_table2(MarginKind::Frequency, Axis::X, ControllerKind::Regular) - 1.0) * 100.0, "%.0f")
       << " % (x) and "
       << f2((paper_table2(MarginKind::Frequency, Axis::Y, ControllerKind::Contingency) /
                  paper_table2(MarginKind::Frequency, Axis::Y, ControllerKind::Regular) - 1.0) * 100.0, "%.0f")
       << " % (y), hardly insignificant; compare the acceleration ratios with the amplitude ratios above: the "
          "frequency rows express the same kind of advantage, compressed by the square root.\n";
  }
  // 3. Random disturbance, Figs. 4-6; 4. sine. Per tail and axis, with the reason of a t = 0 failure.
  for (const char* scen : {"random", "sine"}) {
    const bool random = std::string(scen) == "random";
    std::ostringstream ev;
    bool c1_all = true, c2_claim = true, c1_t0 = false;
    int tails_run = 0, c1_walks = 0, c2_as_claimed = 0;
    for (TailMode tail : {TailMode::Hold, TailMode::Truncated}) {
      const ScenarioRunResult* r = find_scenario(s, tail, scen);
      if (!r) continue;
      const ControllerOutcome* o1 = find_outcome(*r, ControllerKind::Contingency);
      const ControllerOutcome* o2 = find_outcome(*r, ControllerKind::Regular);
      if (!o1 || !o2) continue;
      // Random: "stabilised the first two steps, then fell" = first failure in step 3. Sine: C2 fails.
      const bool c2_ok = o2->failed && (!random || gait_step(c, o2->fail_time) == 3);
      c1_all = c1_all && !o1->failed;
      c2_claim = c2_claim && c2_ok;
      ++tails_run;
      c1_walks += o1->failed ? 0 : 1;
      c2_as_claimed += c2_ok ? 1 : 0;
      ev << " tail " << to_string(tail) << ":";
      for (ControllerKind id : {ControllerKind::Contingency, ControllerKind::Regular})
        for (Axis axis : {Axis::X, Axis::Y}) {
          const AxisRunResult* a = find_axis_run(*r, id, axis);
          if (!a) continue;
          ev << " " << controller_label(id) << " " << axis_name(axis) << " ";
          if (!a->failed) {
            ev << "feasible at every tick;";
            continue;
          }
          ev << "fails at t = " << f2(a->fail_time) << " s (" << gait_phase_text(c, a->fail_time) << ")";
          const InitialLimit* lim = find_limit(s, axis, tail);
          const bool above_limit =
              id == ControllerKind::Contingency && a->fail_tick == 0 && lim && lim->limit && a->bounds.a_max > *lim->limit;
          c1_t0 = c1_t0 || above_limit;
          if (above_limit)
            ev << ": its bound a_max = " << g3(a->bounds.a_max) << " m/s^2 is above the t = 0 limit A* = "
               << f2(*lim->limit, "%.4f") << " m/s^2, so C1 cannot start";
          if (random && id == ControllerKind::Regular && axis == Axis::Y && !a->ticks.empty())
            ev << "; continued on the fallback its y COM ends at " << f2(a->ticks.back().com * 1000, "%.0f") << " mm ("
               << (a->ticks.back().com < 0 ? "right" : "left") << " of the walking line)";
          ev << ";";
        }
    }
    if (random)
      md << "3. **\"Under the random disturbance C1 kept walking while C2 stabilised only the first two steps and then "
            "fell rightward\"** (Figs. 5-6). Verdict: **"
         << (c1_all && c2_claim ? "holds" : "does not hold") << "**: C1 keeps walking in " << c1_walks << " of "
         << tails_run << " tails, C2 first fails in step 3 (\"after two steps\") in " << c2_as_claimed << " of "
         << tails_run << ". Evidence:" << ev.str()
         << (c1_t0 ? " With the paper's random bounds C1 is infeasible from its first tick; the t = 0 section above is "
                     "why, and it means the paper's random run cannot have used these bounds with this initial stance."
                   : "")
         << " Figures: Fig. 6 below.\n";
    else
      md << "4. **\"Under the sinusoidal disturbance C1 handled the gait while C2 failed with a divergent ZMP\"** "
            "(Fig. 6). Verdict: **"
         << (c1_all && c2_claim ? "holds" : "does not hold") << "**: C1 keeps walking in " << c1_walks << " of "
         << tails_run << " tails, C2 fails in " << c2_as_claimed << " of " << tails_run
         << ". Evidence:" << ev.str() << "\n";
  }
  md << "\n";
}

void section_sensitivity(std::ostream& md, const SimConfig& c, const Study& s) {
  md << "## Sensitivity to the choices the paper does not state\n\n";
  md << "Run separately (it takes longer than the main job; its cost is printed before it starts):\n\n```sh\n"
        "scripts/run_sensitivity.sh            # = cmpc-sim sensitivity --config config/paper.toml --out "
        "results/sensitivity\n```\n\n";
  if (!s.sensitivity) {
    md << "**Not included in this report** (" << s.sensitivity_note
       << "). Run the command above, then `scripts/run_study.sh` again (or `cmpc-sim report`).\n\n";
    return;
  }
  md << "From `" << s.sensitivity_csv << "`"
     << (s.sensitivity_config_note.empty() ? " (same configuration as this report)"
                                           : "; **warning: " + s.sensitivity_config_note + "**")
     << ".\n\n";
  md << sensitivity_markdown(*s.sensitivity, c.gait.T_init, s.sensitivity_figure);
}

void section_scenarios(std::ostream& md, const SimConfig& c, const ReportOptions& o, const Study& s) {
  md << "## Scenario outcomes (paper Figs. 4-6)\n\n";
  md << "A controller fails at the first tick whose QP is infeasible (contract section 8); the run then goes on "
        "with the soft fallback so that the trajectories can be plotted.\n\n";
  md << "| scenario | tail | C1 (CMPC) | C2 (regular MPC) |\n|---|---|---|---|\n";
  auto outcome_text = [](const ScenarioRunResult& r, ControllerKind id) -> std::string {
    const ControllerOutcome* oc = find_outcome(r, id);
    if (!oc) return "-";
    const std::string line = summary_line(r, *oc);
    return line.substr(line.find(": ") + 2);
  };
  for (const auto& set : s.sets)
    for (const auto& r : set.runs)
      md << "| " << r.scenario << " | " << to_string(set.tail) << " | " << outcome_text(r, ControllerKind::Contingency) << " | "
         << outcome_text(r, ControllerKind::Regular) << " |\n";
  md << "\nPer axis:\n\n| scenario | tail | controller | axis | result | bounds [a_min, a_max] (m/s^2) |\n"
        "|---|---|---|---|---|---|\n";
  int disagreements = 0, unsolved = 0;
  for (const auto& set : s.sets)
    for (const auto& r : set.runs)
      for (const auto& a : r.runs) {
        disagreements += a.solver_disagreements;
        unsolved += a.unsolved_ticks;
        std::string detail;
        if (!a.failed) {
          detail = "feasible at all " + std::to_string(a.ticks_run) + " ticks";
        } else {
          detail = "first infeasible tick " + std::to_string(a.fail_tick) + " (t = " + f2(a.fail_time) + " s";
          if (a.fail_tick >= 0 && static_cast<std::size_t>(a.fail_tick) < a.ticks.size())
            detail += ", closed-form margin " +
                      f2(a.ticks[static_cast<std::size_t>(a.fail_tick)].feasibility_margin * 1000.0, "%.3f") + " mm";
          detail += "), " + std::to_string(a.fallback_ticks) + " fallback ticks of " + std::to_string(a.ticks_run) +
                    " (outcomes: " + std::to_string(a.outcome_ticks[1]) + " infeasible_fallback, " +
                    std::to_string(a.outcome_ticks[2]) + " solver_failed_fallback, " +
                    std::to_string(a.outcome_ticks[3]) + " centre_held)";
        }
        md << "| " << r.scenario << " | " << to_string(set.tail) << " | " << to_string(a.controller) << " | "
           << axis_name(a.axis) << " | " << detail << " | [" << a.bounds.a_min << ", " << a.bounds.a_max << "] |\n";
      }
  md << "\nSolver vs closed-form feasibility (contract section 8): " << disagreements
     << " ticks where they disagree. " << unsolved
     << " ticks where not even the fallback QP ended Optimal (solver.max_iterations = "
     << (c.max_iterations > 0 ? std::to_string(c.max_iterations) : std::string("0, the solver's default cap"))
     << "); on those the controller holds the centre of the current box (core's axis_controller.hpp), which "
        "affects only the trajectory after a failure.\n\n";
  if (!(o.plots && s.plot_status == 0))
    md << "**Figures were not produced** (" << (o.plots ? "plot command failed: `" + s.plot_cmd + "`" : "--no-plots")
       << ").\n\n";
  md << "### Fig. 4: surface accelerations\n\n![Fig. 4](figures/fig4_disturbances.png)\n\n";
  md << "### Fig. 5: C1's predicted ZMP, both branches, with the ZMP boxes\n\n";
  md << "Sine, t_k = " << g4(c.report.plan_at_sine) << " s:\n\n![Fig. 5 sine](figures/fig5_sine.png)\n\n";
  md << "Random, t_k = " << g4(c.report.plan_at_random) << " s:\n\n![Fig. 5 random](figures/fig5_random.png)\n\n";
  md << "### Fig. 6: ZMP and COM under C1 and C2\n\n![Fig. 6](figures/fig6_zmp_com.png)\n\n"
        "![Fig. 6 time series](figures/fig6_time.png)\n\n";
}

void section_table2_detail(std::ostream& md, const SimConfig& c, const Study& s) {
  md << "## Stability margins in detail (paper Table II)\n\n";
  const MarginsConfig& m = c.margins;
  md << "Margin scenario (contract section 9): x_s = A sin(2 pi f (t - t0)) from t0 = scenario.margin_start = "
     << g3(c.scenario.margin.start)
     << " s on one axis, controller bounds +-A (2 pi f)^2, jerk bounds as in the paper. Amplitude search at f = "
     << m.amplitude_f << " Hz over acceleration amplitudes " << m.amplitude_start << ", "
     << m.amplitude_start + m.amplitude_step << ", ... up to " << m.amplitude_max << " m/s^2; frequency search at A = "
     << m.frequency_A << " m over f = " << m.frequency_start << ", " << m.frequency_start + m.frequency_step
     << ", ... up to " << m.frequency_max
     << " Hz. The margin is the largest grid value below the first failing one; each search walks the grid upwards "
        "and stops at the first failure.\n";
  md << margin_table_markdown(s.margins, c.margins) << "\n";
  long runs = 0, dis = 0;
  for (const auto& r : s.margins) {
    runs += r.result.runs;
    dis += r.result.solver_disagreements;
  }
  md << "Data: `margins.csv`. " << runs << " closed-loop runs in " << f2(s.marg_s, "%.1f") << " s on "
     << c.margins.workers << " worker threads; " << dis
     << " ticks where the solver and the closed-form feasibility disagreed. Each cell: margin (first failing value, "
        "time of its first infeasible tick).\n\n";
  md << "Undisturbed walks (margin scenario at amplitude 0, bounds [0, 0]):";
  for (const auto& u : s.undisturbed)
    md << " " << u.protocol << "/" << to_string(u.tail) << " " << axis_name(u.axis) << " " << controller_label(u.controller)
       << ": " << (u.outcome.passed ? "passes" : "fails at t = " + f2(u.outcome.fail_time) + " s") << ";";
  md << "\n\n";
}

void section_maps(std::ostream& md, const SimConfig& c, const Study& s) {
  md << "## Margin maps (beyond the paper)\n\n";
  const MapConfig& mp = c.map;
  md << "Pass/fail of one run per cell over f = " << mp.f_min << " .. " << mp.f_max << " Hz (" << mp.f_count
     << " values) x acceleration amplitude " << mp.acc_min << " .. " << mp.acc_max << " m/s^2 (" << mp.acc_count
     << " values), steps = " << mp.steps
     << ", both tails. Colour: time of the first infeasible tick; white: survived. Dashed line on the C1 panels: the "
        "t = 0 limit A* (section above).\n\n";
  int pass[2][2][2] = {}, total[2][2][2] = {};
  long dis = 0;
  for (const auto& cell : s.cells) {
    const int ti = cell.tail == TailMode::Hold ? 0 : 1, ai = cell.axis == Axis::X ? 0 : 1,
              ci = cell.controller == ControllerKind::Contingency ? 0 : 1;
    ++total[ti][ai][ci];
    if (cell.passed) ++pass[ti][ai][ci];
    dis += cell.solver_disagreements;
  }
  md << "| tail | axis | C1 cells survived | C2 cells survived |\n|---|---|---|---|\n";
  for (int ti = 0; ti < 2; ++ti)
    for (int ai = 0; ai < 2; ++ai)
      md << "| " << to_string(ti == 0 ? TailMode::Hold : TailMode::Truncated) << " | " << (ai == 0 ? "x" : "y") << " | " << pass[ti][ai][0]
         << " / " << total[ti][ai][0] << " | " << pass[ti][ai][1] << " / " << total[ti][ai][1] << " |\n";
  md << "\n![margin map hold](figures/margin_map_hold.png)\n\n![margin map truncated](figures/margin_map_truncated.png)\n\n";
  md << "Data: `margin_map.csv`. " << s.cells.size() << " runs in " << f2(s.map_s, "%.1f") << " s; " << dis
     << " ticks where the solver and the closed-form feasibility disagreed.\n\n";
}

void section_solver_stats(std::ostream& md, const SimConfig& c, const Study& s) {
  md << "## Solver statistics\n\n";
  md << "Over every tick of the sine and random runs with tail `" << to_string(c.tail)
     << "` (both axes). Iterations are active-set changes; time is the wall time of the whole controller tick "
        "(assembly, closed-form feasibility, solve, and the fallback solve when used), measured with steady_clock "
        "on this machine ("
     << std::thread::hardware_concurrency() << " hardware threads; load average " << s.load_average
     << " when the report started: other processes share the cores, so the maxima include scheduling "
        "noise), in a single-threaded run.\n\n";
  md << "| controller | ticks | hard QP solved | fallback ticks | iterations median | iterations max | tick time median "
        "(us) | p99 (us) | max (us) |\n|---|---|---|---|---|---|---|---|---|\n";
  for (ControllerKind id : {ControllerKind::Contingency, ControllerKind::Regular}) {
    std::vector<double> its, us;
    long hard = 0, fb = 0;
    for (const auto& r : s.sets[0].runs)
      for (const auto& a : r.runs) {
        if (a.controller != id) continue;
        for (const auto& t : a.ticks) {
          its.push_back(t.iterations);
          us.push_back(t.solve_us);
          hard += t.feasible ? 1 : 0;
          fb += t.fallback ? 1 : 0;
        }
      }
    const Stats si = stats_of(its), su = stats_of(us);
    md << "| " << to_string(id) << " | " << si.count << " | " << hard << " | " << fb << " | " << f2(si.median, "%.1f")
       << " | " << f2(si.max, "%.0f") << " | " << f2(su.median, "%.1f") << " | " << f2(su.p99, "%.1f") << " | "
       << f2(su.max, "%.1f") << " |\n";
  }
  md << "\n";
}

void section_tail(std::ostream& md, const SimConfig& c, const Study& s) {
  md << "## Run times\n\n| phase | seconds |\n|---|---|\n| scenario runs (2 tails x 2 scenarios x 2 controllers x 2 "
        "axes) | "
     << f2(s.scen_s, "%.1f") << " |\n| Table II sweep | " << f2(s.marg_s, "%.1f") << " |\n| margin maps | "
     << f2(s.map_s, "%.1f") << " |\n| t = 0 limits and undisturbed walks | " << f2(s.check_s, "%.1f")
     << " |\n| certified start (Table II paper protocol, scenarios, certificate curves, its figure) | "
     << f2(s.cert_s, "%.1f") << " |\n| figures (matplotlib) | " << f2(s.fig_s, "%.1f") << " |\n| total | " << f2(seconds_since(s.start), "%.1f")
     << " |\n\n";
  if (s.sensitivity)
    md << "The sensitivity study (separate command) took " << f2(s.sensitivity->seconds, "%.1f") << " s for "
       << s.sensitivity->runs << " runs.\n\n";
  md << "## Files\n\n- `runs/<tail>/<scenario>_<controller>_<axis>.csv`: per tick t, axis, controller, zmp, com, "
        "com_vel, dcm, surface_acc, feasible, iterations, solve_us, then fallback, closed_form_feasible, status, "
        "feasibility_margin, b_u, b_l, region_lo, region_hi, kkt, bound_violation (frame S, SI units).\n"
        "- `runs/<tail>/<scenario>_<controller>_<axis>_plan_<t_k>.csv`: predicted plans.\n"
        "- `margins.csv`, `margins.md`, `margin_map.csv`, `initial_limit.csv`, `start_certificate.csv`, "
        "`figures/*.png`; "
        "`sensitivity/` when the sensitivity study was run.\n\n";
  md << "## Effective configuration\n\n```toml\n" << to_toml(c) << "```\n";
}

}  // namespace

int write_report(const SimConfig& c, const ReportOptions& o, std::FILE* progress) {
  Study s;
  prepare_output(c, o, s);
  run_scenarios(c, o, s, progress);
  run_table2(c, o, s, progress);
  run_maps(c, o, s, progress);
  run_checks(c, o, s);
  run_certified(c, o, s, progress);
  load_sensitivity(c, o, s);
  make_figures(c, o, s, progress);

  std::ostringstream md;
  section_header(md, c, o);
  section_table2_vs_paper(md, c, s);
  section_initial_limit(md, c, s);
  section_certified_start(md, c, s);
  section_claims(md, c, s);
  section_sensitivity(md, c, s);
  section_scenarios(md, c, o, s);
  section_table2_detail(md, c, s);
  section_maps(md, c, s);
  section_solver_stats(md, c, s);
  section_tail(md, c, s);
  cmpc::tools::write_file_atomically(o.out_dir + "/report.md", md.str());
  if (progress) std::fprintf(progress, "report: %s/report.md (%.1f s)\n", o.out_dir.c_str(), seconds_since(s.start));
  return 0;
}

int write_sensitivity(const SimConfig& c, const SensitivityOptions& so, const ReportOptions& o, std::FILE* progress) {
  fs::create_directories(o.out_dir);
  cmpc::tools::write_file_atomically(o.out_dir + "/config_used.toml",
                  "# Effective configuration of the sensitivity study (file + --set), every key.\n" + to_toml(c));
  const SensitivityRun run = run_sensitivity(c, so, progress);
  write_sensitivity_csv(o.out_dir + "/sensitivity.csv", run);
  int plot_status = -1;
  std::string cmd;
  if (o.plots) {
    const std::string plots_dir = o.plots_dir.empty() ? default_plots_dir() : o.plots_dir;
    cmd = cmpc::tools::shell_quote(o.python) + " " + cmpc::tools::shell_quote(plots_dir + "/sensitivity_figure.py") + " --csv " +
          cmpc::tools::shell_quote(o.out_dir + "/sensitivity.csv") + " --baseline-t-init " + g4(c.gait.T_init) + " --out " +
          cmpc::tools::shell_quote(o.out_dir + "/sensitivity.png");
    if (progress) std::fprintf(progress, "sensitivity: figure: %s\n", cmd.c_str());
    plot_status = std::system(cmd.c_str());
  }
  std::string md = "# Sensitivity of Table II to the unstated choices\n\n" +
                   sensitivity_markdown(run, c.gait.T_init, "sensitivity.png");
  if (o.plots && plot_status != 0) md += "**The figure was not produced** (`" + cmd + "` failed).\n";
  cmpc::tools::write_file_atomically(o.out_dir + "/sensitivity.md", md);
  std::printf("sensitivity: %ld runs in %.1f s (estimated %.0f s); wrote %s/sensitivity.csv, sensitivity.md%s\n",
              run.runs, run.seconds, run.estimated_seconds, o.out_dir.c_str(),
              o.plots && plot_status == 0 ? ", sensitivity.png" : "");
  return o.plots && plot_status != 0 ? 1 : 0;
}

}  // namespace cmpc::sim
