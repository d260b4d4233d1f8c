// Stability margins (contract section 9, paper Table II) and margin maps.
//
// A margin search walks a grid upwards, value_i = start + i step for i = 0 .. count-1, and stops at
// the first value whose run fails; the margin is the value before it. The walk is linear, not a
// bisection: nothing guarantees that failure is monotonic in amplitude or frequency.
#pragma once
#include <cstdio>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "cmpc_sim/closed_loop.hpp"
#include "cmpc_sim/sim_config.hpp"

namespace cmpc::sim {

struct MarginGrid {
  double start = 0.0;
  double step = 0.0;
  int count = 0;
  double value(int i) const;  // start + i step, rounded to 1e-12 so 0.01 steps print as such
  // The grid from start to max inclusive (to a tolerance of 1e-9 step).
  static MarginGrid from_range(double start, double step, double max);
};

struct RunOutcome {
  bool passed = true;
  double fail_time = 0.0;  // s, when !passed
  int solver_disagreements = 0;  // ticks where solver and closed-form feasibility disagreed
};

struct MarginSearchResult {
  std::optional<double> margin;      // largest value before the first failure; empty if value(0) fails
  std::optional<double> first_fail;  // empty: no failure within the grid
  double first_fail_time = 0.0;
  int first_fail_index = -1;
  int runs = 0;
  int solver_disagreements = 0;  // summed over the runs
  bool no_failure_in_grid() const { return !first_fail.has_value(); }
};

MarginSearchResult search_margin(const MarginGrid& grid, const std::function<RunOutcome(double)>& run);

enum class MarginKind { Amplitude, Frequency };
inline const char* to_string(MarginKind k) { return k == MarginKind::Amplitude ? "amplitude" : "frequency"; }

struct MarginJob {
  std::string protocol;  // "paper" | "sustained"
  int steps = 7;
  TailMode tail = TailMode::Hold;
  MarginKind kind = MarginKind::Amplitude;
  Axis axis = Axis::X;
  ControllerId controller = ControllerId::C1;
};

struct MarginJobResult {
  MarginJob job;
  MarginGrid grid;
  MarginSearchResult result;
  double seconds = 0.0;
};

// The config of one margin-scenario run: amplitude is the acceleration amplitude A (2 pi f)^2.
SimConfig margin_run_config(const SimConfig& base, int steps, TailMode tail, Axis axis, double A, double f);
RunOutcome run_margin_case(const SimConfig& cfg, ControllerId controller, Axis axis);

// All of Table II: protocols x tails x kinds x axes x controllers, on `workers` threads. Progress
// goes to `progress` (stderr in the CLI) when not null. Results come back in job order.
std::vector<MarginJobResult> run_margin_sweep(const SimConfig& base, int workers, std::FILE* progress);

std::string margin_table_markdown(const std::vector<MarginJobResult>& results, const MarginsConfig& m);
void write_margins_csv(const std::string& path, const std::vector<MarginJobResult>& results);

// Margin maps: pass/fail and failure time over frequency x acceleration amplitude.
struct MapCell {
  TailMode tail = TailMode::Hold;
  Axis axis = Axis::X;
  ControllerId controller = ControllerId::C1;
  double f = 0.0;        // Hz
  double acc = 0.0;      // m/s^2, acceleration amplitude
  double A = 0.0;        // m, position amplitude
  bool passed = true;
  double fail_time = 0.0;
  int solver_disagreements = 0;
};
std::vector<MapCell> run_margin_map(const SimConfig& base, int workers, std::FILE* progress);
void write_map_csv(const std::string& path, const std::vector<MapCell>& cells);

// Runs `count` independent tasks on `workers` threads (task i is called once with i); the first
// exception any task throws is rethrown after all workers stopped.
void parallel_for(int count, int workers, const std::function<void(int)>& task);

}  // namespace cmpc::sim
