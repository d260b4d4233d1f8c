// Stability margins (contract section 9, paper Table II) and margin maps.
//
// A margin search walks a grid upwards, value_i = start + i step for i = 0 .. count-1, and stops at
// the first value whose run fails; the margin is the value before it. The walk is linear, not a
// bisection: nothing guarantees that failure is monotonic in amplitude or frequency.
#pragma once
#include <atomic>
#include <chrono>
#include <cstdio>
#include <mutex>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "cmpc/feasibility.hpp"
#include "cmpc_sim/closed_loop.hpp"
#include "cmpc_sim/sim_config.hpp"
#include "cmpc_tools/atomic_output.hpp"

namespace cmpc::sim {

struct MarginGrid {
  double start = 0.0;
  double step = 0.0;
  int count = 0;
  double value(int i) const;  // start + i step, rounded to 1e-12 so 0.01 steps print as such
  // The grid from start to max inclusive (to a tolerance of 1e-9 step). Throws ConfigError naming
  // `step_key` when it is empty or larger than kMaxGridCount (checked_grid_count).
  static MarginGrid from_range(double start, double step, double max, const std::string& step_key = "margins grid");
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
  ControllerKind controller = ControllerKind::Contingency;
};

struct MarginJobResult {
  MarginJob job;
  MarginGrid grid;
  MarginSearchResult result;
  double seconds = 0.0;
};

// The config of one margin-scenario run: amplitude is the acceleration amplitude A (2 pi f)^2.
SimConfig margin_run_config(const SimConfig& base, int steps, TailMode tail, Axis axis, double A, double f);
RunOutcome run_margin_case(const SimConfig& cfg, ControllerKind controller, Axis axis);

// One margin search of `job` on `base` (its gait, scenario start offset, bounds, solver).
MarginJobResult run_margin_job(const SimConfig& base, const MarginJob& job);

// All of Table II: protocols x tails x kinds x axes x controllers, on `workers` threads. Progress
// goes to `progress` (stderr in the CLI) when not null. Results come back in job order.
std::vector<MarginJobResult> run_margin_sweep(const SimConfig& base, int workers, std::FILE* progress);

std::string margin_table_markdown(const std::vector<MarginJobResult>& results, const MarginsConfig& m);
void write_margins_csv(const std::string& path, const std::vector<MarginJobResult>& results);

// Margin maps: pass/fail and failure time over frequency x acceleration amplitude.
struct MapCell {
  TailMode tail = TailMode::Hold;
  Axis axis = Axis::X;
  ControllerKind controller = ControllerKind::Contingency;
  double f = 0.0;        // Hz
  double acc = 0.0;      // m/s^2, acceleration amplitude
  double A = 0.0;        // m, position amplitude
  bool passed = true;
  double fail_time = 0.0;
  int solver_disagreements = 0;
};
std::vector<MapCell> run_margin_map(const SimConfig& base, int workers, std::FILE* progress);
void write_map_csv(const std::string& path, const std::vector<MapCell>& cells);

// The t = 0 feasibility limit of C1 (contract section 8 at tick 0 of the margin scenario).
// At t = 0 the COM rests at the origin (xi_0 = 0) and a_0 = 0 whatever f and the start offset, the
// bounds are +-A_a: the tick-0 QP depends on the acceleration amplitude A_a only. With n coupled
// elements, L = sum_i A_i lo_i, H = sum_i A_i hi_i, W = sum_{i>=n} A_i (hi_i - lo_i), the closed
// form is feasible iff  b_u <= xi_0 - L,  -b_l <= H - xi_0  and  b_u - b_l <= W.  Every b grows
// with A_a; with the hold tail b_u = (j_max/w^3)(1 - e^{-w A_a/j_max}) (A_a <= j_max T_c), so
// each condition b <= c gives  A_a <= -(j/w) ln(1 - w^3 c / j), or no limit when w^3 c / j is
// at least 1 - e^{-w T_c} (the largest b any amplitude gives).
struct InitialLimit {
  Axis axis = Axis::X;
  TailMode tail = TailMode::Hold;
  double omega = 0.0, j_max = 0.0, j_min = 0.0;  // j_min < 0
  double xi0 = 0.0, L = 0.0, H = 0.0, W = 0.0;   // m
  double c_upper = 0.0, c_lower = 0.0, c_width = 0.0;  // allowed b_u, -b_l, b_u - b_l
  bool feasible_at_zero = false;        // the undisturbed tick 0 (A_a = 0)
  std::optional<double> limit;          // m/s^2; empty: no amplitude makes tick 0 infeasible
  std::optional<double> formula_limit;  // the logarithm above (hold tail, j_min = -j_max only)
  const char* binding = "";             // "upper", "lower" or "width": the condition that fails first
};

// The limit from core's start certificate (cmpc/start_certificate.hpp, contract section 11: the
// bisection on envelope_integral, the logarithm for the hold tail). `base` supplies everything but
// the scenario (axis, tail given here).
InitialLimit initial_amplitude_limit(const SimConfig& base, Axis axis, TailMode tail);
// Core's own tick-0 check: ContingencyMpc::assemble at k = 0 with bounds +-acc, then
// check_feasibility (what the closed loop does at its first tick).
FeasibilityReport<double> initial_tick_feasibility(const SimConfig& base, Axis axis, TailMode tail, double acc);
void write_initial_limit_csv(const std::string& path, const std::vector<InitialLimit>& limits);
// The controller parameters of the tick-0 analysis: `base`'s model, horizon and jerk bounds on
// `axis`, tail `tail`, acceleration bounds +-acc.
AxisControllerParams<double> start_params(const SimConfig& base, Axis axis, TailMode tail, double acc);

// Shows "label: done/total ..." on stderr: one updating line on a terminal, a line per 10 % elsewhere.
class Progress {
 public:
  Progress(std::FILE* out, const char* label, int total);
  void advance(int runs);  // one task done, `runs` closed-loop runs in it; thread-safe

 private:
  std::FILE* out_;
  const char* label_;
  int total_;
  bool tty_;
  std::chrono::steady_clock::time_point t0_;
  std::atomic<int> done_{0};
  std::atomic<long> runs_{0};
  int last_decile_ = -1;
  std::mutex mutex_;
};


// The paper's Table II, quoted from ../shared/paper/cmpc-bipedal-moving-surface.tex (table
// "tab:margin"): amplitude margins at f_s = 1.25 Hz in m/s^2, frequency margins at A = 0.5 cm in Hz.
double paper_table2(MarginKind kind, Axis axis, ControllerKind controller);

// Runs `count` independent tasks on `workers` threads (task i is called once with i); the first
// exception any task throws is rethrown after all workers stopped.
void parallel_for(int count, int workers, const std::function<void(int)>& task);

}  // namespace cmpc::sim
