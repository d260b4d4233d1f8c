// cmpc-sim: the command line of the simulator. Subcommands run | margins | map | report; each takes
// --config FILE, --set section.key=value (repeatable) and --out DIR. Exit status: 0 done (a
// controller failing is a result, not an error), 1 run-time error, 2 bad configuration or usage.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "cmpc_sim/margins.hpp"
#include "cmpc_sim/report.hpp"
#include "cmpc_sim/scenario_runner.hpp"
#include "cmpc_sim/sensitivity.hpp"
#include "cmpc_sim/sim_config.hpp"

namespace {

using namespace cmpc::sim;

struct CommonOptions {
  std::string config;
  std::vector<std::string> sets;
  std::string out;
};

void add_common(CLI::App* app, CommonOptions& o, const std::string& default_out) {
  o.out = default_out;
  app->add_option("--config", o.config, "TOML configuration (default: built-in paper values)");
  app->add_option("--set", o.sets, "override one key, section.key=value (repeatable)");
  app->add_option("--out", o.out, "output directory")->capture_default_str();
}

std::string joined_command(int argc, char** argv) {
  std::string s = "cmpc-sim";
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    const bool plain = a.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-./=:,+") ==
                       std::string::npos;
    s += " " + (plain && !a.empty() ? a : "'" + a + "'");
  }
  return s;
}

void write_config_used(const std::string& out, const SimConfig& c) {
  std::filesystem::create_directories(out);
  std::ofstream(out + "/config_used.toml") << "# Effective configuration (file + --set), every key.\n" << to_toml(c);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"cmpc-sim: closed-loop simulation of CMPC (C1) and intrinsically stable MPC (C2) on a moving surface"};
  app.require_subcommand(0, 1);
  bool help_config = false;
  app.add_flag("--help-config", help_config, "list every configuration key and its type");

  CommonOptions run_o, margins_o, map_o, report_o;
  CLI::App* run = app.add_subcommand("run", "one scenario (scenario.kind), the selected controllers, both axes");
  add_common(run, run_o, "out");
  std::vector<double> plan_at;
  std::string dump_qp;
  bool no_timing = false, stop_at_failure = false;
  run->add_option("--plan-at", plan_at, "keep the predicted plans of the tick at this time, s (repeatable)");
  run->add_option("--dump-qp", dump_qp, "write every QP solved in the cmpc-qp 1 text format to FILE");
  run->add_flag("--no-timing", no_timing, "write solve_us as 0, so that equal configs give identical files");
  run->add_flag("--stop-at-failure", stop_at_failure,
                "end an axis's run at its first infeasible tick (default: go on with the fallback)");

  CLI::App* margins = app.add_subcommand("margins", "the Table II sweep (margins.csv, margins.md)");
  add_common(margins, margins_o, "out");
  int workers = 0;
  bool quiet = false;
  margins->add_option("-j,--workers", workers, "worker threads (default: margins.workers)");
  margins->add_flag("-q,--quiet", quiet, "no progress on stderr");

  CLI::App* map = app.add_subcommand("map", "margin maps over frequency x amplitude (margin_map.csv)");
  add_common(map, map_o, "out");
  map->add_option("-j,--workers", workers, "worker threads (default: margins.workers)");
  map->add_flag("-q,--quiet", quiet, "no progress on stderr");

  CLI::App* report = app.add_subcommand("report", "the whole study: runs, Table II, maps, figures, report.md");
  add_common(report, report_o, "results");
  ReportOptions ro;
  bool no_plots = false;
  report->add_option("--plots-dir", ro.plots_dir, "directory of make_figures.py (default: the source tree's)");
  report->add_option("--python", ro.python, "Python with matplotlib")->capture_default_str();
  report->add_flag("--no-plots", no_plots, "skip the figures");
  report->add_option("-j,--workers", workers, "worker threads (default: margins.workers)");
  report->add_flag("-q,--quiet", quiet, "no progress on stderr");

  // sensitivity: Table II over the unstated choices (tools/sim/include/cmpc_sim/sensitivity.hpp).
  CommonOptions sens_o;
  CLI::App* sens = app.add_subcommand("sensitivity", "Table II vs T_init, init_region, tail, disturbance phase");
  add_common(sens, sens_o, "results/sensitivity");
  SensitivityOptions sens_opt;
  ReportOptions sens_plot;
  bool sens_no_plots = false;
  sens->add_option("--t-init", sens_opt.t_init, "gait.T_init values, s")->capture_default_str();
  sens->add_option("--offsets", sens_opt.offsets, "scenario.margin_start values, s")->capture_default_str();
  sens->add_option("--plots-dir", sens_plot.plots_dir, "directory of sensitivity_figure.py (default: the source tree's)");
  sens->add_option("--python", sens_plot.python, "Python with matplotlib")->capture_default_str();
  sens->add_flag("--no-plots", sens_no_plots, "skip the figure");
  sens->add_option("-j,--workers", workers, "worker threads (default: margins.workers)");
  sens->add_flag("-q,--quiet", quiet, "no progress on stderr");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  if (help_config) {
    std::cout << "Configuration keys (TOML section.key; --set section.key=value):\n" << describe_keys()
              << "Supported horizons N: " << supported_horizons_text() << "; n: 1, 2, 3.\n";
    return 0;
  }
  if (app.get_subcommands().empty()) {
    std::cout << app.help();
    return 2;
  }

  try {
    std::FILE* progress = quiet ? nullptr : stderr;
    if (run->parsed()) {
      const SimConfig c = load_config(run_o.config, run_o.sets);
      ScenarioRunOptions so;
      so.plan_at = plan_at;
      so.timing = !no_timing;
      so.stop_at_failure = stop_at_failure;
      so.dump_qp_path = dump_qp;
      write_config_used(run_o.out, c);
      const ScenarioRunResult r = run_scenario(c, so, run_o.out);
      for (const auto& o : r.outcomes) std::cout << summary_line(r, o) << "\n";
      for (const auto& a : r.runs)
        if (a.solver_disagreements > 0)
          std::cout << "warning: " << to_string(a.controller) << " " << axis_name(a.axis) << ": "
                    << a.solver_disagreements << " ticks where the solver and the closed-form feasibility disagree\n";
      std::cout << "wrote " << r.files.size() << " files to " << run_o.out << "\n";
      return 0;
    }
    if (margins->parsed()) {
      SimConfig c = load_config(margins_o.config, margins_o.sets);
      if (workers > 0) c.margins.workers = workers;
      write_config_used(margins_o.out, c);
      const auto t0 = std::chrono::steady_clock::now();
      const auto results = run_margin_sweep(c, c.margins.workers, progress);
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      write_margins_csv(margins_o.out + "/margins.csv", results);
      const std::string md = margin_table_markdown(results, c.margins);
      std::ofstream(margins_o.out + "/margins.md") << md;
      long runs = 0;
      for (const auto& r : results) runs += r.result.runs;
      std::cout << md << "\n" << runs << " runs in " << s << " s on " << c.margins.workers << " workers; wrote "
                << margins_o.out << "/margins.csv\n";
      return 0;
    }
    if (map->parsed()) {
      SimConfig c = load_config(map_o.config, map_o.sets);
      if (workers > 0) c.margins.workers = workers;
      write_config_used(map_o.out, c);
      const auto t0 = std::chrono::steady_clock::now();
      const auto cells = run_margin_map(c, c.margins.workers, progress);
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      write_map_csv(map_o.out + "/margin_map.csv", cells);
      std::cout << cells.size() << " runs in " << s << " s; wrote " << map_o.out << "/margin_map.csv\n";
      return 0;
    }
    if (sens->parsed()) {
      SimConfig c = load_config(sens_o.config, sens_o.sets);
      sens_opt.workers = workers;
      sens_plot.out_dir = sens_o.out;
      sens_plot.plots = !sens_no_plots;
      return write_sensitivity(c, sens_opt, sens_plot, progress);
    }
    if (report->parsed()) {
      SimConfig c = load_config(report_o.config, report_o.sets);
      if (workers > 0) c.margins.workers = workers;
      ro.out_dir = report_o.out;
      ro.plots = !no_plots;
      ro.command_line = joined_command(argc, argv);
      ro.config_file = report_o.config;
      const int status = write_report(c, ro, progress);
      std::cout << "report: " << report_o.out << "/report.md\n";
      return status;
    }
  } catch (const ConfigError& e) {
    std::cerr << "cmpc-sim: config error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "cmpc-sim: error: " << e.what() << "\n";
    return 1;
  }
  return 2;
}
