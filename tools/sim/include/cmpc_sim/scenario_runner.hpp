// A scenario run as `cmpc-sim run` does it: every selected controller on every moving axis, the
// per-tick CSVs, the plan snapshots and the summary.
#pragma once
#include <cstdio>
#include <string>
#include <vector>

#include "cmpc_sim/closed_loop.hpp"
#include "cmpc_sim/sim_config.hpp"

namespace cmpc::sim {

struct ScenarioRunOptions {
  bool stop_at_failure = false;  // default: continue with the fallback, so the CSV covers the run
  bool timing = true;            // false: solve_us written as 0 (byte-identical outputs)
  std::vector<double> plan_at;   // s
  std::string dump_qp_path;      // empty: no dump
  std::FILE* progress = nullptr;  // non-null: a line per axis run
};

struct ControllerOutcome {
  ControllerKind controller = ControllerKind::Contingency;
  bool failed = false;
  double fail_time = 0.0;
  std::vector<Axis> fail_axes;  // the axes failing at fail_time (earliest failure)
};

struct ScenarioRunResult {
  std::string scenario;  // sine | random | margin | none
  std::vector<AxisRunResult> runs;
  std::vector<ControllerOutcome> outcomes;
  std::vector<std::string> files;  // written, relative to the output directory
};

std::vector<ControllerKind> selected_controllers(const SimConfig& c);
std::vector<Axis> moving_axes(const SimConfig& c);  // margin: its one axis; else x and y

// Runs and writes <scenario>_<controller>_<axis>.csv (and plans) into out_dir (created).
ScenarioRunResult run_scenario(const SimConfig& c, const ScenarioRunOptions& opt, const std::string& out_dir);

// "c1: survived" / "c2: failed at t = 0.93 s on axis y".
std::string summary_line(const ScenarioRunResult& r, const ControllerOutcome& o);

// Per-tick CSV: t,axis,controller,zmp,com,com_vel,dcm,surface_acc,feasible,iterations,solve_us, then
// fallback,closed_form_feasible,status,feasibility_margin,b_u,b_l,region_lo,region_hi,kkt,bound_violation,outcome
// (outcome: core's TickOutcome name, hard_solved / infeasible_fallback / solver_failed_fallback / centre_held).
void write_trace_csv(const std::string& path, const AxisRunResult& r);
// Plan CSV: k,t_k,i,t,feasible,U_u,U_l,region_lo,region_hi (C1) or k,t_k,i,t,feasible,U,region_lo,region_hi (C2).
void write_plan_csv(const std::string& path, const AxisRunResult& r, const PlanSnapshot& p, double dt);

}  // namespace cmpc::sim
