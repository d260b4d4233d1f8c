// `cmpc-sim report`: the whole study of the paper (Figs. 4-6, Table II) plus margin maps, written
// as <out>/report.md with its CSVs and figures. The report states what was run and measured only.
#pragma once
#include <cstdio>
#include <string>

#include "cmpc_sim/sim_config.hpp"

namespace cmpc::sim {

struct ReportOptions {
  std::string out_dir = "results";
  std::string plots_dir;           // scripts/plots; empty: the source tree's
  std::string python = "/usr/bin/python3";
  bool plots = true;               // false: CSVs and report only
  std::string command_line;        // as invoked, for the report
  std::string config_file;         // as given (may be empty: built-in defaults)
};

std::string default_plots_dir();

// Returns the process exit status (0: report written; figures that failed are noted in it).
int write_report(const SimConfig& c, const ReportOptions& o, std::FILE* progress);

}  // namespace cmpc::sim
