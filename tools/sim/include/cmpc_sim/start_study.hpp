// The study of the certified start (contract section 11, config [start]): Table II and the paper's
// scenarios with start.policy = wait, and the certificate's curves for the figure
// figures/start_certificate.png. The report (report.cpp) formats them.
#pragma once
#include <string>
#include <vector>

#include "cmpc_sim/closed_loop.hpp"
#include "cmpc_sim/margins.hpp"
#include "cmpc_sim/sim_config.hpp"
#include "cmpc_sim/start_policy.hpp"

namespace cmpc::sim {

// One scenario (sine, random) on one tail, both controllers and axes, with the certified start.
struct CertifiedScenario {
  TailMode tail = TailMode::Hold;
  ScenarioKind kind = ScenarioKind::Sine;
  StartDecision decision;
  SimConfig walked;                 // the configuration the runs walked (T_init extended by the wait)
  std::vector<AxisRunResult> runs;  // c1 x, c1 y, c2 x, c2 y
  const AxisRunResult* find(ControllerKind ctrl, Axis axis) const;
};

struct CertifiedStudy {
  double max_wait = 0.0;                    // s, the one value of every run
  std::vector<MarginJobResult> margins;     // protocol paper, both tails, start.policy = wait
  std::vector<CertifiedScenario> scenarios;
  double seconds = 0.0;
};

// `base` with start.policy = wait (its start.max_wait kept): the paper protocol's Table II and the
// sine and random runs, on `workers` threads.
CertifiedStudy run_certified_study(const SimConfig& base, int workers);

// The certifiable symmetric amplitude against the initial stance and against the start DCM.
struct StartCurvePoint {
  std::string sweep;  // "T_init" or "xi0"
  Axis axis = Axis::X;
  TailMode tail = TailMode::Hold;
  double T_init = 0.0;  // s
  double xi0 = 0.0;     // m
  LimitKind kind = LimitKind::None;
  double limit = 0.0;   // m/s^2 when kind is Limited
  StartCondition binding = StartCondition::None;
};
// T_init = 0, 0.01, ..., 1 s at xi0 = 0; xi0 across the initial box (x: +-d_x/2, y: +-(s_y+d_y)/2)
// in 81 points at the configured T_init; a_0 = 0, the configured jerk bounds; both axes and tails.
std::vector<StartCurvePoint> start_certificate_curves(const SimConfig& base);
void write_start_certificate_csv(const std::string& path, const std::vector<StartCurvePoint>& points);

}  // namespace cmpc::sim
