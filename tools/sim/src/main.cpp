// cmpc-sim: the command line of the simulator. Subcommands run | margins | map | report; each takes
// --config FILE, --set section.key=value (repeatable), --out DIR, --force and --allow-large.
// Exit status (tools/sim/README.md): 0 done (a controller failing is a result, not an error),
// 1 run-time error (a write failed, out of memory), 2 usage or configuration error (one line
// naming the option, key or file; a cost beyond the limits; a non-empty --out without --force),
// 3 the output directory is in use by another run.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <new>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "cmpc_tools/interrupt.hpp"
#include "cmpc_sim/margins.hpp"
#include "cmpc_tools/cli.hpp"
#include "cmpc_sim/report.hpp"
#include "cmpc_sim/run_cost.hpp"
#include "cmpc_sim/scenario_runner.hpp"
#include "cmpc_sim/sensitivity.hpp"
#include "cmpc_sim/sim_config.hpp"
#include "cmpc_sim/start_policy.hpp"
#include "cmpc_tools/atomic_output.hpp"
#include "cmpc_tools/output_dir.hpp"
#include "cmpc_tools/text.hpp"

namespace {

using namespace cmpc::sim;
using cmpc::tools::OutputDirClaim;
using cmpc::tools::OutputDirError;
using cmpc::tools::write_file_atomically;

struct CommonOptions {
  std::string config;
  std::vector<std::string> sets;
  std::string out;
  bool force = false;
  bool allow_large = false;
};

void add_common(CLI::App* app, CommonOptions& o, const std::string& default_out) {
  o.out = default_out;
  app->add_option("--config", o.config, "TOML configuration (default: built-in paper values)");
  app->add_option("--set", o.sets, "override one key, section.key=value (repeatable)");
  app->add_option("--out", o.out, "output directory")->capture_default_str();
  app->add_flag("--force", o.force, "write into a non-empty --out, removing the previous run's files first");
  app->add_flag("--allow-large", o.allow_large, "run even when the estimated cost is beyond the limits");
}

// Estimates above this many seconds are announced, with progress (CMPC_SIM_ANNOUNCE_SECONDS
// overrides it, so that a test can see both without a long run).
double announce_seconds() {
  const char* v = std::getenv("CMPC_SIM_ANNOUNCE_SECONDS");
  char* end = nullptr;
  const double s = v ? std::strtod(v, &end) : 0.0;
  return v && end != v && s >= 0.0 ? s : kAnnounceSeconds;
}

// The simulator walks its configured gait; a planner scenario is the firmware's (cmpc-sil,
// cmpc-plant): refused, not ignored.
void refuse_planner(const SimConfig& c) {
  if (c.planner.scenario != cmpc::tools::PlannerScenario::None)
    throw ConfigError("planner.scenario", "cmpc-sim walks the configured gait; planner scenarios run in cmpc-sil and cmpc-plant");
}

// Loads the configuration, estimates the command's cost, refuses it beyond the limits, and says
// it when it is long.
SimConfig load_checked(const CommonOptions& o, Command cmd, int workers_override) {
  SimConfig c = load_config(o.config, o.sets);
  refuse_planner(c);
  if (workers_override > 0) c.margins.workers = workers_override;
  if (cmd == Command::Run) check_core_accepts(c);
  const RunCost cost = estimate_cost(c, cmd, c.margins.workers);
  check_cost(cost, o.allow_large);
  if (cost.seconds > announce_seconds())
    std::fprintf(stderr, "cmpc-sim %s: estimated %s\n", to_string(cmd), describe(cost).c_str());
  return c;
}

std::string joined_command(int argc, char** argv) {
  std::string s = "cmpc-sim";
  for (int i = 1; i < argc; ++i) s += " " + cmpc::tools::shell_quote(argv[i]);
  return s;
}

void write_config_used(OutputDirClaim& dir, const SimConfig& c) {
  write_file_atomically(dir.path("config_used.toml"),
                        "# Effective configuration (file + --set), every key.\n" + to_toml(c));
  dir.record("config_used.toml");
}

// What each command rewrites, removed first under --force (with the previous run's manifest).
// "*.ext" removes every top-level file with that ending.
const std::vector<std::string> kReportOutputs = {"runs", "figures", "config_used.toml", "*.csv", "*.md"};
const std::vector<std::string> kReportFiles = {"runs", "figures", "config_used.toml", "margins.csv",
                                               "margins.md", "margin_map.csv", "report.md"};

}  // namespace

// Every option of the command line, filled by CLI11.
struct Cli {
  CommonOptions run, margins, map, report, sens;
  std::vector<double> plan_at;
  std::string dump_qp;
  bool no_timing = false, stop_at_failure = false;
  int workers = 0;
  bool quiet = false;
  ReportOptions ro;
  bool no_plots = false;
  SensitivityOptions sens_opt;
  ReportOptions sens_plot;
  bool sens_no_plots = false;
};

// One function per subcommand: load and check the configuration, claim --out, run, write.
int cmd_run(Cli& o, std::FILE* progress) {
  (void)progress;
  const SimConfig c = load_checked(o.run, Command::Run, 0);
  ScenarioRunOptions so;
  so.plan_at = o.plan_at;
  so.timing = !o.no_timing;
  so.stop_at_failure = o.stop_at_failure;
  so.dump_qp_path = o.dump_qp;
  if (estimate_cost(c, Command::Run, 1).seconds > announce_seconds()) so.progress = stderr;
  OutputDirClaim dir(o.run.out, o.run.force, {"*.csv", "config_used.toml"});
  write_config_used(dir, c);
  const ScenarioRunResult r = run_scenario(c, so, o.run.out);
  for (const auto& f : r.files) dir.record(f);
  dir.write_manifest();
  // The start certificate's line (contract section 11) when a start policy is set; none prints as before.
  if (c.start.policy != StartPolicy::None)
    std::cout << "start (policy " << to_string(c.start.policy) << ", max_wait " << c.start.max_wait
              << " s): " << decide_start(c).text << "\n";
  for (const auto& oc : r.outcomes) std::cout << summary_line(r, oc) << "\n";
  for (const auto& a : r.runs)
    if (a.solver_disagreements > 0)
      std::cout << "warning: " << to_string(a.controller) << " " << axis_name(a.axis) << ": "
                << a.solver_disagreements << " ticks where the solver and the closed-form feasibility disagree\n";
  std::cout << "wrote " << r.files.size() << " files to " << o.run.out << "\n";
  return 0;
}

int cmd_margins(Cli& o, std::FILE* progress) {
  const SimConfig c = load_checked(o.margins, Command::Margins, o.workers);
  OutputDirClaim dir(o.margins.out, o.margins.force, {"*.csv", "*.md", "config_used.toml"});
  write_config_used(dir, c);
  const auto t0 = std::chrono::steady_clock::now();
  const auto results = run_margin_sweep(c, c.margins.workers, progress);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  write_margins_csv(dir.path("margins.csv"), results);
  dir.record("margins.csv");
  const std::string md = margin_table_markdown(results, c.margins);
  write_file_atomically(dir.path("margins.md"), md);
  dir.record("margins.md");
  dir.write_manifest();
  long runs = 0;
  for (const auto& r : results) runs += r.result.runs;
  std::cout << md << "\n" << runs << " runs in " << s << " s on " << c.margins.workers << " workers; wrote "
            << o.margins.out << "/margins.csv\n";
  return 0;
}

int cmd_map(Cli& o, std::FILE* progress) {
  const SimConfig c = load_checked(o.map, Command::Map, o.workers);
  OutputDirClaim dir(o.map.out, o.map.force, {"*.csv", "*.md", "config_used.toml"});
  write_config_used(dir, c);
  const auto t0 = std::chrono::steady_clock::now();
  const auto cells = run_margin_map(c, c.margins.workers, progress);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  write_map_csv(dir.path("margin_map.csv"), cells);
  dir.record("margin_map.csv");
  dir.write_manifest();
  std::cout << cells.size() << " runs in " << s << " s; wrote " << o.map.out << "/margin_map.csv\n";
  return 0;
}

int cmd_report(Cli& o, std::FILE* progress, int argc, char** argv) {
  const SimConfig c = load_checked(o.report, Command::Report, o.workers);
  OutputDirClaim dir(o.report.out, o.report.force, kReportOutputs);
  o.ro.out_dir = o.report.out;
  o.ro.plots = !o.no_plots;
  o.ro.command_line = joined_command(argc, argv);
  o.ro.config_file = o.report.config;
  const int status = write_report(c, o.ro, progress);
  for (const auto& f : kReportFiles) dir.record(f);
  dir.write_manifest();
  std::cout << "report: " << o.report.out << "/report.md\n";
  return status;
}

// Prints its own cost estimate up front (sensitivity.cpp times one variant first).
int cmd_sensitivity(Cli& o, std::FILE* progress) {
  const SimConfig c = load_config(o.sens.config, o.sens.sets);
  refuse_planner(c);
  OutputDirClaim dir(o.sens.out, o.sens.force, {"*.csv", "*.md", "*.png"});
  o.sens_opt.workers = o.workers;
  o.sens_plot.out_dir = o.sens.out;
  o.sens_plot.plots = !o.sens_no_plots;
  const int status = write_sensitivity(c, o.sens_opt, o.sens_plot, progress);
  dir.write_manifest();
  return status;
}

int main(int argc, char** argv) {
  // SIGINT/SIGTERM: the temporary being written is removed, then the default action (complete or absent).
  cmpc::tools::install_interrupt_handlers(cmpc::tools::InterruptMode::Exit);
  CLI::App app{"cmpc-sim: closed-loop simulation of CMPC (C1) and intrinsically stable MPC (C2) on a moving surface"};
  app.require_subcommand(0, 1);
  bool help_config = false;
  app.add_flag("--help-config", help_config, "list every configuration key and its type");

  Cli o;
  CLI::App* run = app.add_subcommand("run", "one scenario (scenario.kind), the selected controllers, both axes");
  add_common(run, o.run, "out");
  run->add_option("--plan-at", o.plan_at, "keep the predicted plans of the tick at this time, s (repeatable)");
  run->add_option("--dump-qp", o.dump_qp, "write every QP solved in the cmpc-qp 2 text format to FILE");
  run->add_flag("--no-timing", o.no_timing, "write solve_us as 0, so that equal configs give identical files");
  run->add_flag("--stop-at-failure", o.stop_at_failure,
                "end an axis's run at its first infeasible tick (default: go on with the fallback)");

  CLI::App* margins = app.add_subcommand("margins", "the Table II sweep (margins.csv, margins.md)");
  add_common(margins, o.margins, "out");
  margins->add_option("-j,--workers", o.workers, "worker threads (default: margins.workers)");
  margins->add_flag("-q,--quiet", o.quiet, "no progress on stderr");

  CLI::App* map = app.add_subcommand("map", "margin maps over frequency x amplitude (margin_map.csv)");
  add_common(map, o.map, "out");
  map->add_option("-j,--workers", o.workers, "worker threads (default: margins.workers)");
  map->add_flag("-q,--quiet", o.quiet, "no progress on stderr");

  CLI::App* report = app.add_subcommand("report", "the whole study: runs, Table II, maps, figures, report.md");
  add_common(report, o.report, "results");
  report->add_option("--plots-dir", o.ro.plots_dir, "directory of make_figures.py (default: the source tree's)");
  report->add_option("--python", o.ro.python, "Python with matplotlib")->capture_default_str();
  report->add_flag("--no-plots", o.no_plots, "skip the figures");
  report->add_option("-j,--workers", o.workers, "worker threads (default: margins.workers)");
  report->add_flag("-q,--quiet", o.quiet, "no progress on stderr");

  // sensitivity: Table II over the unstated choices (tools/sim/include/cmpc_sim/sensitivity.hpp).
  CLI::App* sens = app.add_subcommand("sensitivity", "Table II vs T_init, init_region, tail, disturbance phase");
  add_common(sens, o.sens, "results/sensitivity");
  sens->add_option("--t-init", o.sens_opt.t_init, "gait.T_init values, s")->capture_default_str();
  sens->add_option("--offsets", o.sens_opt.offsets, "scenario.margin_start values, s")->capture_default_str();
  sens->add_option("--plots-dir", o.sens_plot.plots_dir, "directory of sensitivity_figure.py (default: the source tree's)");
  sens->add_option("--python", o.sens_plot.python, "Python with matplotlib")->capture_default_str();
  sens->add_flag("--no-plots", o.sens_no_plots, "skip the figure");
  sens->add_option("-j,--workers", o.workers, "worker threads (default: margins.workers)");
  sens->add_flag("-q,--quiet", o.quiet, "no progress on stderr");

  if (const int rc = cmpc::tools::parse_or_exit(app, argc, argv, "cmpc-sim: usage error: ", " (see cmpc-sim --help)"); rc >= 0)
    return rc;
  if (help_config) {
    std::cout << "Configuration keys (TOML section.key; --set section.key=value):\n" << describe_keys()
              << "Supported horizons N: " << supported_horizons_text() << "; n: 1, 2, 3.\n";
    return 0;
  }
  if (app.get_subcommands().empty()) {
    std::cerr << "cmpc-sim: usage error: a subcommand is required: run, margins, map, report or sensitivity (see cmpc-sim --help)\n";
    return 2;
  }

  try {
    std::FILE* progress = o.quiet ? nullptr : stderr;
    if (run->parsed()) return cmd_run(o, progress);
    if (margins->parsed()) return cmd_margins(o, progress);
    if (map->parsed()) return cmd_map(o, progress);
    if (report->parsed()) return cmd_report(o, progress, argc, argv);
    if (sens->parsed()) return cmd_sensitivity(o, progress);
  } catch (const ConfigError& e) {
    std::cerr << "cmpc-sim: config error: " << e.what() << "\n";
    return 2;
  } catch (const OutputDirError& e) {
    std::cerr << "cmpc-sim: " << e.what() << "\n";
    return e.kind() == OutputDirError::Kind::Busy ? 3 : e.kind() == OutputDirError::Kind::NotEmpty ? 2 : 1;
  } catch (const std::bad_alloc&) {
    std::cerr << "cmpc-sim: error: out of memory (see the estimate; lower the key it names)\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "cmpc-sim: error: " << e.what() << "\n";
    return 1;
  }
  return 2;
}
