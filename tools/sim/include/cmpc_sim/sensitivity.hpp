// `cmpc-sim sensitivity`: Table II (protocol paper) as a function of choices the paper does not
// state: the initial double stance gait.T_init, gait.init_region, the tail, and the phase of the
// margin disturbance relative to the gait (scenario.margin_start). Every combination of the grids
// is one variant; each variant runs the 8 margin searches (kind x axis x controller).
#pragma once
#include <cstdio>
#include <string>
#include <vector>

#include "cmpc_sim/margins.hpp"
#include "cmpc_sim/sim_config.hpp"

namespace cmpc::sim {

struct SensitivityOptions {
  std::vector<double> t_init = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0};  // s
  std::vector<double> offsets = {0.0, 0.05, 0.1, 0.15, 0.2, 0.25};  // s, one gait cycle (2 steps)
  std::vector<InitRegion> regions = {InitRegion::Hull, InitRegion::Moving};
  std::vector<TailMode> tails = {TailMode::Hold, TailMode::Truncated};
  int workers = 0;  // 0: margins.workers
};

struct SensitivityVariant {
  double T_init = 0.25;
  InitRegion region = InitRegion::Hull;
  TailMode tail = TailMode::Hold;
  double offset = 0.0;
};

struct SensitivityCell {
  SensitivityVariant variant;
  MarginKind kind = MarginKind::Amplitude;
  Axis axis = Axis::X;
  ControllerKind controller = ControllerKind::Contingency;
  MarginGrid grid;
  MarginSearchResult result;
  // The margin as a number: the margin, 0 when the first grid value fails, the grid's last value
  // when nothing failed.
  double value() const;
};

struct SensitivityRun {
  std::vector<SensitivityCell> cells;
  int variants = 0;
  int steps = 7;
  long runs = 0;
  double seconds = 0.0;
  double estimated_seconds = 0.0;  // printed before the sweep
  int workers = 1;
};

// Runs the grid; progress and the cost estimate (measured on the baseline variant first) go to
// `progress` when not null.
SensitivityRun run_sensitivity(const SimConfig& base, const SensitivityOptions& o, std::FILE* progress);

void write_sensitivity_csv(const std::string& path, const SensitivityRun& run);
// Reads what write_sensitivity_csv wrote (for the report). Throws on a malformed file.
SensitivityRun read_sensitivity_csv(const std::string& path, const MarginsConfig& m);

// The markdown section: the range table and the figure (`figure` is its path as the markdown
// file will see it). `baseline` is the config's own T_init (the table's reference variant).
std::string sensitivity_markdown(const SensitivityRun& run, double baseline_t_init, const std::string& figure);

}  // namespace cmpc::sim
