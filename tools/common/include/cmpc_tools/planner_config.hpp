// The planner node's scripted scenarios (issue 18): the [planner] table of the simulator's TOML and
// its --set planner.* keys (tools/sim's sim_config.cpp reads and range-checks them; cmpc-sil and
// cmpc-plant run them, tools/common planner_node.hpp sends them). Plain data, no dependencies.
#pragma once
#include <cstdint>

namespace cmpc::tools {

// What the planner node sends. None: no planner, the firmware walks its configured gait.
//   straight     exactly the configured GaitParams straight walk (gait.plan_end continue: for ever;
//                stop: gait.steps steps, no closing step)
//   turn         feet along an arc of turn_radius through turn_angle (left for > 0), each foot's
//                yaw the arc's tangent, then a closing step beside the last foot
//   side_step    steps sideways by side_step per step of each foot, x unchanged
//   in_place     stepping in place
//   start_stop   a straight walk of `steps` and a closing step, `pause` s standing with an empty
//                queue, the same walk again (sent restart_lead before its start: the paper's cost
//                leaves a stopped robot's DCM near its support's edge, and 0.25 s of lead is then
//                too little to start, the closed form says)
//   replan       at event_at the steps from the next-but-one on are replaced by a walk of stride
//                replan_stride (same number of steps) and a closing step
//   late / partial / overlap / infeasible: a straight walk of `steps` with a closing step, and at
//                event_at a plan the firmware must refuse (start time in the past; frames never all
//                sent, then a new plan id; replaces the step in single stance; a step
//                infeasible_offset away): the robot keeps its previous plan
enum class PlannerScenario : std::uint8_t {
  None,
  Straight,
  Turn,
  SideStep,
  InPlace,
  StartStop,
  Replan,
  Late,
  Partial,
  Overlap,
  Infeasible,
};

inline constexpr struct {
  const char* name;
  PlannerScenario value;
} kPlannerScenarioNames[] = {
    {"none", PlannerScenario::None},          {"straight", PlannerScenario::Straight},
    {"turn", PlannerScenario::Turn},          {"side_step", PlannerScenario::SideStep},
    {"in_place", PlannerScenario::InPlace},   {"start_stop", PlannerScenario::StartStop},
    {"replan", PlannerScenario::Replan},      {"late", PlannerScenario::Late},
    {"partial", PlannerScenario::Partial},    {"overlap", PlannerScenario::Overlap},
    {"infeasible", PlannerScenario::Infeasible},
};

constexpr const char* to_string(PlannerScenario s) {
  for (const auto& n : kPlannerScenarioNames)
    if (n.value == s) return n.name;
  return "unknown";
}

struct PlannerConfig {
  PlannerScenario scenario = PlannerScenario::None;
  int steps = 8;                   // steps of a walk (turn: from the arc; start_stop: per walk)
  double turn_radius = 0.5;        // m, of the walk's centre line
  double turn_angle = 1.5707963;   // rad, heading change along the arc (> 0 left)
  double side_step = 0.02;         // m per step of each foot (> 0 left)
  double pause = 2.0;              // s standing between start_stop's walks (> restart_lead)
  double restart_lead = 1.0;       // s: a walk from standing (start_stop's second, or a walk sent
                                   // again after a refusal) starts this long after it is sent
  double event_at = 0.7;           // s (plan clock): the re-plan or the refused plan is sent
  double replan_stride = 0.025;    // m, the re-planned walk's stride
  double infeasible_offset = 0.5;  // m, how far (x) the infeasible plan's steps are moved
  double settle = 1.0;             // s standing after the plan's last step (run.duration = 0)
};

// Every key's range, one table for the reader's checks and --help-config's text.
struct PlannerLimits {
  static constexpr int kStepsMax = 200;
  static constexpr double kRadiusMin = 0.1, kRadiusMax = 100.0;     // m
  static constexpr double kAngleMax = 3.14;                          // rad (FootYaw carries +-3.142)
  static constexpr double kSideStepMax = 0.5;                        // m
  static constexpr double kPauseMax = 60.0, kEventMax = 3600.0;      // s
  static constexpr double kLeadMin = 0.01, kLeadMax = 10.0;          // s
  static constexpr double kStrideMax = 0.5;                          // m
  static constexpr double kOffsetMin = 0.01, kOffsetMax = 10.0;      // m
  static constexpr double kSettleMax = 60.0;                         // s
};

}  // namespace cmpc::tools
