// The start policy of a run (contract section 11.4, config [start]): core's start certificate of
// C1 on both axes, from the plant's start state (COM at rest at the origin, a_0 = a(0)) with the
// configured bounds, decides whether the walk starts now, after a wait in double stance, or not.
// One gait for both axes, so the wait is the longer axis's; C2's runs get the same decision (C1 is
// the controller with a contingency to certify), so both controllers walk the same plan.
#pragma once
#include <string>

#include "cmpc/start_certificate.hpp"
#include "cmpc_sim/sim_config.hpp"

namespace cmpc::sim {

struct StartDecision {
  StartPolicy policy = StartPolicy::None;
  bool refused = false;       // the run does not start (counts as a failure at t = 0)
  int wait_ticks = 0;         // extra ticks of initial double stance
  double wait = 0.0;          // s, wait_ticks dt
  double T_init = 0.0;        // s, the initial double stance the run walks
  AxisStartCertificate<double> cert[2];  // x, y
  // One line for a supervisor: "can start now", "can start in 0.18 s", "cannot start: ...".
  std::string text;
};

// The decision for `c` (whatever its policy: `none` decides "start now" but still certifies).
// Throws std::runtime_error when core refuses the configuration (a loaded config does not).
StartDecision decide_start(const SimConfig& c);

// The configuration the run walks when it starts: the initial double stance extended by the wait
// (and an explicit run.duration by the same), policy none so the closed loop is the unchanged one.
SimConfig started_config(const SimConfig& c, const StartDecision& d);

}  // namespace cmpc::sim
