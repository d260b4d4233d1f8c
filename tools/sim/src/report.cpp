#include "cmpc_sim/report.hpp"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "cmpc_sim/margins.hpp"
#include "cmpc_sim/scenario_runner.hpp"

#ifndef CMPC_SIM_DEFAULT_PLOTS_DIR
#define CMPC_SIM_DEFAULT_PLOTS_DIR "scripts/plots"
#endif

namespace cmpc::sim {

std::string default_plots_dir() { return CMPC_SIM_DEFAULT_PLOTS_DIR; }

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

std::string f2(double v, const char* fmt = "%.2f") {
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

const char* tail_name(TailMode t) { return t == TailMode::Hold ? "hold" : "truncated"; }

std::string shell_quote(const std::string& s) {
  if (!s.empty() && s.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-./=:,+") ==
                        std::string::npos)
    return s;
  std::string q = "'";
  for (char ch : s) q += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
  return q + "'";
}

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

struct ScenarioSet {
  TailMode tail;
  std::vector<ScenarioRunResult> runs;  // sine, random
};

std::string outcome_text(const ScenarioRunResult& r, ControllerId id) {
  for (const auto& o : r.outcomes) {
    if (o.controller != id) continue;
    std::string s = summary_line(r, o);
    return s.substr(s.find(": ") + 2);
  }
  return "-";
}

std::string axis_detail(const AxisRunResult& a, long ticks_total) {
  if (!a.failed) return "feasible at all " + std::to_string(ticks_total) + " ticks";
  std::string s = "first infeasible tick " + std::to_string(a.fail_tick) + " (t = " + f2(a.fail_time) + " s";
  if (a.fail_tick >= 0 && static_cast<std::size_t>(a.fail_tick) < a.ticks.size())
    s += ", closed-form margin " + f2(a.ticks[static_cast<std::size_t>(a.fail_tick)].feasibility_margin * 1000.0, "%.3f") +
         " mm";
  return s + "), " + std::to_string(a.fallback_ticks) + " fallback ticks of " + std::to_string(ticks_total) +
         " (outcomes: " + std::to_string(a.outcome_ticks[1]) + " infeasible_fallback, " +
         std::to_string(a.outcome_ticks[2]) + " solver_failed_fallback, " + std::to_string(a.outcome_ticks[3]) +
         " centre_held)";
}

}  // namespace

int write_report(const SimConfig& c, const ReportOptions& o, std::FILE* progress) {
  namespace fs = std::filesystem;
  const auto t_start = Clock::now();
  std::string load_average = "unknown";
  {
    std::ifstream la("/proc/loadavg");
    std::string one, five, fifteen;
    if (la >> one >> five >> fifteen) load_average = one + " " + five + " " + fifteen;
  }
  const std::string out = o.out_dir;
  fs::create_directories(out + "/runs");
  fs::create_directories(out + "/figures");
  {
    std::ofstream f(out + "/config_used.toml");
    f << "# Effective configuration of this report (file + --set), every key.\n" << to_toml(c);
  }

  // 1. The paper's scenarios, both controllers, both tails; the configured tail feeds the figures.
  const auto t_scen = Clock::now();
  const TailMode tails[2] = {c.tail, c.tail == TailMode::Hold ? TailMode::Truncated : TailMode::Hold};
  std::vector<ScenarioSet> sets;
  for (TailMode tail : tails) {
    ScenarioSet set{tail, {}};
    for (ScenarioKind kind : {ScenarioKind::Sine, ScenarioKind::Random}) {
      SimConfig sc = c;
      sc.tail = tail;
      sc.controller = ControllerChoice::Both;
      sc.scenario.kind = kind;
      ScenarioRunOptions ro;
      ro.plan_at = {kind == ScenarioKind::Sine ? c.report.plan_at_sine : c.report.plan_at_random};
      set.runs.push_back(run_scenario(sc, ro, out + "/runs/" + tail_name(tail)));
      if (progress) {
        for (const auto& oc : set.runs.back().outcomes)
          std::fprintf(progress, "report: tail %s: %s\n", tail_name(tail), summary_line(set.runs.back(), oc).c_str());
      }
    }
    sets.push_back(std::move(set));
  }
  const double scen_seconds = seconds_since(t_scen);

  // 2. Table II.
  const auto t_marg = Clock::now();
  const std::vector<MarginJobResult> margins = run_margin_sweep(c, c.margins.workers, progress);
  const double marg_seconds = seconds_since(t_marg);
  write_margins_csv(out + "/margins.csv", margins);
  const std::string margin_md = margin_table_markdown(margins, c.margins);
  { std::ofstream(out + "/margins.md") << margin_md; }
  long margin_runs = 0, margin_disagreements = 0;
  for (const auto& r : margins) {
    margin_runs += r.result.runs;
    margin_disagreements += r.result.solver_disagreements;
  }

  // 3. Margin maps.
  const auto t_map = Clock::now();
  const std::vector<MapCell> cells = run_margin_map(c, c.margins.workers, progress);
  const double map_seconds = seconds_since(t_map);
  write_map_csv(out + "/margin_map.csv", cells);

  // 4. Figures.
  const auto t_fig = Clock::now();
  const std::string plots_dir = o.plots_dir.empty() ? default_plots_dir() : o.plots_dir;
  std::string plot_cmd = shell_quote(o.python) + " " + shell_quote(plots_dir + "/make_figures.py") + " --runs " +
                         shell_quote(out + "/runs/" + tail_name(c.tail)) + " --map " +
                         shell_quote(out + "/margin_map.csv") + " --out " + shell_quote(out + "/figures") +
                         " --plan-sine " + f2(c.report.plan_at_sine, "%.4g") + " --plan-random " +
                         f2(c.report.plan_at_random, "%.4g");
  int plot_status = -1;
  if (o.plots) {
    if (progress) std::fprintf(progress, "report: figures: %s\n", plot_cmd.c_str());
    plot_status = std::system(plot_cmd.c_str());
  }
  const double fig_seconds = seconds_since(t_fig);

  // 5. The report.
  std::ostringstream md;
  md << "# CMPC (C1) vs intrinsically stable MPC (C2) on a moving surface: simulation study\n\n";
  md << "Generated by `cmpc-sim report`. Everything below was measured by this run; nothing is tuned.\n\n";
  md << "## How it was produced\n\n```sh\n" << o.command_line << "\n```\n\n";
  md << "Config file: `" << (o.config_file.empty() ? "(built-in defaults)" : o.config_file)
     << "`; the effective configuration (file and `--set`, every key) is `config_used.toml`, reproduced at the end. ";
  md << "Horizon N = " << c.N << ", T_c = " << c.T_c << " s, dt = " << f2(c.dt(), "%.4g") << " s, n = " << c.n
     << ", plant RK4 with " << c.substeps << " sub-steps per tick. Figures use tail `" << tail_name(c.tail)
     << "`; outcomes are given for both tails.\n\n";
  md << "Single scenario runs can be repeated with e.g.\n\n```sh\ncmpc-sim run --config "
     << (o.config_file.empty() ? "config/paper.toml" : o.config_file)
     << " --set scenario.kind=sine --set horizon.tail=" << tail_name(c.tail) << " --plan-at "
     << f2(c.report.plan_at_sine, "%.4g") << " --out out/sine\n```\n\n";

  md << "## Scenario outcomes (paper Figs. 4-6)\n\n";
  md << "A controller fails at the first tick whose QP is infeasible (contract section 8); the run then goes on "
        "with the soft fallback so that the trajectories can be plotted.\n\n";
  md << "| scenario | tail | C1 (CMPC) | C2 (regular MPC) |\n|---|---|---|---|\n";
  for (const auto& set : sets)
    for (const auto& r : set.runs)
      md << "| " << r.scenario << " | " << tail_name(set.tail) << " | " << outcome_text(r, ControllerId::C1) << " | "
         << outcome_text(r, ControllerId::C2) << " |\n";
  md << "\nPer axis:\n\n| scenario | tail | controller | axis | result | bounds [a_min, a_max] (m/s^2) |\n"
        "|---|---|---|---|---|---|\n";
  int disagreements = 0, unsolved = 0;
  for (const auto& set : sets)
    for (const auto& r : set.runs)
      for (const auto& a : r.runs) {
        disagreements += a.solver_disagreements;
        unsolved += a.unsolved_ticks;
        md << "| " << r.scenario << " | " << tail_name(set.tail) << " | " << to_string(a.controller) << " | "
           << axis_name(a.axis) << " | " << axis_detail(a, static_cast<long>(a.ticks_run)) << " | [" << a.bounds.a_min
           << ", " << a.bounds.a_max << "] |\n";
      }
  md << "\nSolver vs closed-form feasibility (contract section 8): " << disagreements
     << " ticks where they disagree. " << unsolved
     << " ticks where not even the fallback QP ended Optimal (solver.max_iterations = "
     << (c.max_iterations > 0 ? std::to_string(c.max_iterations) : std::string("0, the solver's default cap"))
     << "); on those the controller holds the centre of the current box (core's axis_controller.hpp), which "
        "affects only the trajectory after a failure.\n\n";

  const bool have_figs = o.plots && plot_status == 0;
  if (!have_figs)
    md << "**Figures were not produced** (" << (o.plots ? "plot command failed: `" + plot_cmd + "`" : "--no-plots")
       << ").\n\n";
  md << "### Fig. 4: surface accelerations\n\n![Fig. 4](figures/fig4_disturbances.png)\n\n";
  md << "### Fig. 5: C1's predicted ZMP, both branches, with the ZMP boxes\n\n";
  md << "Sine, t_k = " << f2(c.report.plan_at_sine, "%.4g") << " s:\n\n![Fig. 5 sine](figures/fig5_sine.png)\n\n";
  md << "Random, t_k = " << f2(c.report.plan_at_random, "%.4g")
     << " s:\n\n![Fig. 5 random](figures/fig5_random.png)\n\n";
  md << "### Fig. 6: ZMP and COM under C1 and C2\n\n![Fig. 6](figures/fig6_zmp_com.png)\n\n"
        "![Fig. 6 time series](figures/fig6_time.png)\n\n";

  md << "## Stability margins (paper Table II)\n\n";
  const MarginsConfig& m = c.margins;
  md << "Margin scenario (contract section 9): x_s = A sin(2 pi f t) from t = 0 on one axis, controller bounds "
        "+-A (2 pi f)^2, jerk bounds as in the paper. Amplitude search at f = "
     << m.amplitude_f << " Hz over acceleration amplitudes " << m.amplitude_start << ", " << m.amplitude_start + m.amplitude_step
     << ", ... up to " << m.amplitude_max << " m/s^2; frequency search at A = " << m.frequency_A << " m over f = "
     << m.frequency_start << ", " << m.frequency_start + m.frequency_step << ", ... up to " << m.frequency_max
     << " Hz. The margin is the largest grid value below the first failing one; each search walks the grid upwards "
        "and stops at the first failure. Protocol paper: steps = "
     << m.paper_steps << "; sustained: steps = " << m.sustained_steps << ".\n";
  md << margin_md << "\n";
  md << "Data: `margins.csv`. " << margin_runs << " closed-loop runs in " << f2(marg_seconds, "%.1f") << " s on "
     << c.margins.workers << " worker threads; " << margin_disagreements
     << " ticks where the solver and the closed-form feasibility disagreed.\n\n";
  md << "Each cell: margin (first failing value, time of its first infeasible tick).\n\n";

  md << "## Margin maps (beyond the paper)\n\n";
  const MapConfig& mp = c.map;
  md << "Pass/fail of one run per cell over f = " << mp.f_min << " .. " << mp.f_max << " Hz (" << mp.f_count
     << " values) x acceleration amplitude " << mp.acc_min << " .. " << mp.acc_max << " m/s^2 (" << mp.acc_count
     << " values), steps = " << mp.steps << ", both tails. Colour: time of the first infeasible tick; white: survived.\n\n";
  int map_pass[2][2][2] = {};
  int map_total[2][2][2] = {};
  for (const auto& cell : cells) {
    const int ti = cell.tail == TailMode::Hold ? 0 : 1, ai = cell.axis == Axis::X ? 0 : 1,
              ci = cell.controller == ControllerId::C1 ? 0 : 1;
    ++map_total[ti][ai][ci];
    if (cell.passed) ++map_pass[ti][ai][ci];
  }
  md << "| tail | axis | C1 cells survived | C2 cells survived |\n|---|---|---|---|\n";
  for (int ti = 0; ti < 2; ++ti)
    for (int ai = 0; ai < 2; ++ai)
      md << "| " << (ti == 0 ? "hold" : "truncated") << " | " << (ai == 0 ? "x" : "y") << " | " << map_pass[ti][ai][0]
         << " / " << map_total[ti][ai][0] << " | " << map_pass[ti][ai][1] << " / " << map_total[ti][ai][1] << " |\n";
  md << "\n![margin map hold](figures/margin_map_hold.png)\n\n![margin map truncated](figures/margin_map_truncated.png)\n\n";
  long map_disagreements = 0;
  for (const auto& cell : cells) map_disagreements += cell.solver_disagreements;
  md << "Data: `margin_map.csv`. " << cells.size() << " runs in " << f2(map_seconds, "%.1f") << " s; "
     << map_disagreements << " ticks where the solver and the closed-form feasibility disagreed.\n\n";

  md << "## Solver statistics\n\n";
  md << "Over every tick of the sine and random runs with tail `" << tail_name(c.tail)
     << "` (both axes). Iterations are active-set changes; time is the wall time of the whole controller tick "
        "(assembly, closed-form feasibility, solve, and the fallback solve when used), measured with steady_clock "
        "on this machine ("
     << std::thread::hardware_concurrency() << " hardware threads; load average " << load_average
     << " when the report started: other processes share the cores, so the maxima include scheduling "
        "noise), in a single-threaded run.\n\n";
  md << "| controller | ticks | hard QP solved | fallback ticks | iterations median | iterations max | tick time median (us) | p99 (us) | max (us) |\n"
        "|---|---|---|---|---|---|---|---|---|\n";
  for (ControllerId id : {ControllerId::C1, ControllerId::C2}) {
    std::vector<double> its, us;
    long hard = 0, fb = 0;
    for (const auto& r : sets[0].runs)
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
  md << "\n## Run times\n\n| phase | seconds |\n|---|---|\n| scenario runs (2 tails x 2 scenarios x 2 controllers x 2 axes) | "
     << f2(scen_seconds, "%.1f") << " |\n| Table II sweep | " << f2(marg_seconds, "%.1f") << " |\n| margin maps | "
     << f2(map_seconds, "%.1f") << " |\n| figures (matplotlib) | " << f2(fig_seconds, "%.1f") << " |\n| total | "
     << f2(seconds_since(t_start), "%.1f") << " |\n\n";
  md << "## Files\n\n- `runs/<tail>/<scenario>_<controller>_<axis>.csv`: per tick t, axis, controller, zmp, com, "
        "com_vel, dcm, surface_acc, feasible, iterations, solve_us, then fallback, closed_form_feasible, status, "
        "feasibility_margin, b_u, b_l, region_lo, region_hi, kkt, bound_violation (frame S, SI units).\n"
        "- `runs/<tail>/<scenario>_<controller>_<axis>_plan_<t_k>.csv`: predicted plans.\n"
        "- `margins.csv`, `margins.md`, `margin_map.csv`, `figures/*.png`.\n\n";
  md << "## Effective configuration\n\n```toml\n" << to_toml(c) << "```\n";
  {
    std::ofstream f(out + "/report.md");
    f << md.str();
    if (!f) throw std::runtime_error("error writing " + out + "/report.md");
  }
  if (progress) std::fprintf(progress, "report: %s/report.md (%.1f s)\n", out.c_str(), seconds_since(t_start));
  return 0;
}

}  // namespace cmpc::sim
