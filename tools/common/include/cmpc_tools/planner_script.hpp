// A planner scenario's footsteps (planner_config.hpp), computed once before a run: every step with
// its index (1, 2, ... like the straight walk's), swing foot, landing point and yaw in the surface
// frame, and its times on the 1 ms grid the wire carries (FootstepPlanHeader.StartTime and
// FootstepTiming's durations are 1 ms quanta), so a plan appended at the end of the last queued
// step's double stance joins it exactly. Host tools only (std::vector, exceptions).
#pragma once
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "cmpc/zmp_region_plan.hpp"
#include "cmpc_tools/planner_config.hpp"

namespace cmpc::tools {

struct ScriptStep {
  std::int32_t index = 0;   // 1, 2, ...
  Foot foot = Foot::Right;  // the swing foot
  double x = 0.0, y = 0.0;  // where it lands, m
  double yaw = 0.0;         // rad
  std::int64_t start_ms = 0;  // its single stance begins, plan clock
  std::int64_t t_ss_ms = 0, t_ds_ms = 0;
  std::int64_t end_ms() const { return start_ms + t_ss_ms + t_ds_ms; }
};

struct PlannerScript {
  PlannerScenario scenario = PlannerScenario::None;
  std::vector<ScriptStep> steps;         // indices 1 .. size(), consecutive
  std::vector<std::size_t> walk_starts;  // positions in `steps` where a walk starts from standing
  std::int64_t event_ms = -1;            // the scenario's event (re-plan or refused plan), or -1
  // Where the gait's half sizes and grid came from (the node builds re-plans with them).
  GaitParams<double> gait{};
  PlannerConfig config{};

  const ScriptStep& step(std::int32_t index) const { return steps.at(static_cast<std::size_t>(index - 1)); }
  bool has(std::int32_t index) const { return index >= 1 && static_cast<std::size_t>(index) <= steps.size(); }
  std::int32_t last_index() const { return static_cast<std::int32_t>(steps.size()); }
  // The end of the last step's double stance, s (the plan's end; the robot stands after it).
  double end_s() const { return steps.empty() ? 0.0 : static_cast<double>(steps.back().end_ms()) * 1e-3; }
  // The walk (walk_starts entry) step `index` belongs to, and the index of that walk's last step.
  std::size_t walk_of(std::int32_t index) const;
  std::int32_t walk_last(std::size_t walk) const;
};

// A scenario that cannot be built: key() names the setting to blame.
class ScriptError : public std::runtime_error {
 public:
  ScriptError(const std::string& key, const std::string& problem)
      : std::runtime_error(key + ": " + problem), key_(key), problem_(problem) {}
  const std::string& key() const { return key_; }
  const std::string& problem() const { return problem_; }

 private:
  std::string key_, problem_;
};

// A time on the 1 ms grid, or ScriptError naming `key` (the wire carries 1 ms quanta; a plan's
// times must join to 1e-6 s).
std::int64_t grid_ms(const std::string& key, double seconds);

// The scenario's steps. `straight` with gait.plan_end = continue walks for ever: steps are made up
// to run_until_s (the run's end plus its horizon). Throws ScriptError.
PlannerScript build_script(const PlannerConfig& p, const GaitParams<double>& gait, double run_until_s);

// The re-plan scenario's new steps from index r on (r >= 2): a straight walk from the feet before
// step r, with stride p.replan_stride, as many steps as the old script had from r to its walk's end
// (the last one a closing step beside the foot before it), timed from step r's start.
std::vector<ScriptStep> replan_tail(const PlannerScript& s, std::int32_t r);

}  // namespace cmpc::tools
