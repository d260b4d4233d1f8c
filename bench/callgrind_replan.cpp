// The instructions a footstep re-plan costs (issue 18): the paper's C1 (N = 100, double) on both
// axes walking a planner's queue (contract section 12) over a LIP plant on a still surface, with a
// plan of 6 steps checked at tick 20 and one of 4 appended at tick 60 (its last step closes beside
// the other foot: the robot stops on both feet at 2.0 s and stands to 3 s) (replan_checked: core's rules
// and both axes' closed form, what the firmware runs in the tick a plan completes). Under
//   valgrind --tool=callgrind --instr-atstart=no --callgrind-out-file=DIR/cg.%p cmpc-bench-replan
// instrumentation is on for each tick (both axes' tick()) and each check, dumped apart and labelled
// "tick K" or "replan K"; outside valgrind the macros are no-ops. Exit 0, or 1 when a tick fails or
// a plan is not accepted (the measurement would not be of the path it names).
#include <valgrind/callgrind.h>

#include <cstdio>
#include <memory>
#include <string>

#include "cmpc/axis_controller.hpp"
#include "cmpc/replan_check.hpp"
#include "cmpc/straight_walk_planner.hpp"
#include "cmpc_tools/lip_plant.hpp"
#include "cmpc_tools/paper_setup.hpp"

namespace {

using namespace cmpc;
using Ctrl = ContingencyAxisController<double, 100, 1>;
using Queue = FootstepQueue<double, kFootstepCapacity>;
constexpr std::int64_t kTicks = 300;  // 3 s: the walk ends at 2.0 s, then standing

// n straight steps of 0.05 m from the index `first` (odd: the right foot), from x0; `close`: the
// last lands beside the other foot (a stop on both feet).
FootstepPlan<double> walk(int first, double start, int n, double x0, bool close) {
  FootstepPlan<double> p;
  p.first_index = first;
  p.start_time = start;
  p.count = n;
  p.complete = true;
  for (int i = 0; i < n; ++i) {
    Footstep<double>& s = p.steps[i];
    s.index = first + i;
    s.foot = (first + i) % 2 == 0 ? Foot::Left : Foot::Right;
    const double x = close && i + 1 == n ? x0 + 0.05 * i : x0 + 0.05 * (i + 1);
    s.box = FootBox<double>{x, s.foot == Foot::Left ? 0.05 : -0.05, 0.01, 0.01};
    s.t_ss = 0.1;
    s.t_ds = 0.05;
  }
  return p;
}

}  // namespace

int main() {
  struct Axes {
    Ctrl c[2];
  };
  auto axes = std::make_unique<Axes>();  // 2 x ~100 KB: off the stack
  Ctrl (&ctrl)[2] = axes->c;
  const double a_max[2] = {0.04, 0.22};  // the paper's sine bounds, m/s^2
  for (int a = 0; a < 2; ++a) {
    AxisControllerParams<double> p;
    p.horizon_time = tools::paper::kHorizonTime;
    p.rho_scale = tools::paper::kRhoScale;
    p.bounds = {-a_max[a], a_max[a], -tools::paper::kJerkBound[a], tools::paper::kJerkBound[a]};
    SolverSettings<double> s;
    s.feasibility_tol = tools::paper::kFeasibilityTol;
    if (ctrl[a].configure(p, GaitParams<double>{}, a == 0 ? Axis::X : Axis::Y, s) != Status::Ok) return 1;
  }
  auto queue = std::make_unique<Queue>();
  auto candidate = std::make_unique<Queue>();
  FootBox<double> left, right;
  straight_walk_feet(ctrl[0].formulation().plan(), left, right);
  if (queue->place_feet(left, right) != Status::Ok) return 1;
  queue->set_next_index(1);
  const double omega = ctrl[0].formulation().omega(), dt = ctrl[0].formulation().dt();
  tools::PlantState plant[2] = {{0.0, 0.0}, {0.0, 0.0}};
  int accepted = 0;
  for (std::int64_t k = 0; k < kTicks; ++k) {
    const double t = static_cast<double>(k) * dt;
    AxisMeasurement<double> m[2];
    for (int a = 0; a < 2; ++a) {
      m[a].com = plant[a].com;
      m[a].com_vel = plant[a].com_vel;
    }
    if (k == 20 || k == 60) {
      const FootstepPlan<double> plan = k == 20 ? walk(1, 0.5, 6, 0.0, false) : walk(7, 0.5 + 6 * 0.15, 4, 0.30, true);
      CALLGRIND_START_INSTRUMENTATION;
      const PlanStatus st = replan_checked(*queue, *candidate, plan, t, k, ctrl, m);
      CALLGRIND_STOP_INSTRUMENTATION;
      CALLGRIND_DUMP_STATS_AT(("replan " + std::to_string(k)).c_str());
      if (st != PlanStatus::Accepted) {
        std::fprintf(stderr, "bench replan: the plan of tick %lld was refused (%s)\n", static_cast<long long>(k),
                     to_string(st));
        return 1;
      }
      ++accepted;
    }
    queue->advance(t);
    AxisTickOutput<double> out[2];
    CALLGRIND_START_INSTRUMENTATION;
    const Status s0 = ctrl[0].tick(k, *queue, m[0], out[0]);
    const Status s1 = ctrl[1].tick(k, *queue, m[1], out[1]);
    CALLGRIND_STOP_INSTRUMENTATION;
    CALLGRIND_DUMP_STATS_AT(("tick " + std::to_string(k)).c_str());
    if (s0 != Status::Ok || s1 != Status::Ok) return 1;
    if (out[0].solve.iterations + out[1].solve.iterations > 20)  // the expensive ticks, named
      std::printf("tick %lld: %d + %d iterations\n", static_cast<long long>(k), out[0].solve.iterations, out[1].solve.iterations);
    if (out[0].outcome != TickOutcome::HardSolved || out[1].outcome != TickOutcome::HardSolved)
      std::printf("tick %lld: x %s, y %s\n", static_cast<long long>(k), to_string(out[0].outcome), to_string(out[1].outcome));
    for (int a = 0; a < 2; ++a)
      plant[a] = tools::integrate_tick(plant[a], out[a].zmp, t, dt, tools::paper::kSubsteps, omega,
                                       [](double) { return 0.0; });
  }
  std::printf("bench replan: %d ticks, %d plans accepted, final queue %d steps\n", static_cast<int>(kTicks), accepted, queue->count());
  return 0;
}
