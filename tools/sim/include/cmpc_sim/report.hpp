// `cmpc-sim report`: the whole study of the paper (Figs. 4-6, Table II) beside the paper's own
// values, the t = 0 feasibility limit, the paper's claims checked, margin maps, written as
// <out>/report.md with its CSVs and figures; `cmpc-sim sensitivity` writes the sensitivity study
// that the report includes when it finds it. The report states what was run and measured only.
#pragma once
#include <cstdio>
#include <string>

#include "cmpc_sim/sensitivity.hpp"
#include "cmpc_sim/sim_config.hpp"

namespace cmpc::sim {

struct ReportOptions {
  std::string out_dir = "results";
  std::string plots_dir;           // scripts/plots; empty: the source tree's
  std::string python = "/usr/bin/python3";
  bool plots = true;               // false: CSVs and report only
  std::string command_line;        // as invoked, for the report
  std::string config_file;         // as given (may be empty: built-in defaults)
  // The sensitivity study's directory (its sensitivity.csv); empty: <out_dir>/sensitivity.
  std::string sensitivity_dir;
};

std::string default_plots_dir();

// Returns the process exit status (0: report written; figures that failed are noted in it).
int write_report(const SimConfig& c, const ReportOptions& o, std::FILE* progress);

// `cmpc-sim sensitivity`: runs the study, writes <out>/sensitivity.csv, sensitivity.md and
// sensitivity.png (scripts/plots/sensitivity_figure.py). Returns the exit status.
int write_sensitivity(const SimConfig& c, const SensitivityOptions& s, const ReportOptions& o, std::FILE* progress);

}  // namespace cmpc::sim
