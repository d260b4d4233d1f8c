// The configuration of the host tools that run the firmware loop against the simulator's plant
// (cmpc-plant, cmpc-sil, cmpc-replay, cmpc-fw-lockstep's rig): the simulator's TOML file and --set
// keys (tools/sim's load_config), plus two sections of their own given only with --set:
// firmware.* (a few of the firmware's settings) and plant.* (the plant node's accelerometers).
// The firmware side is the FIRMWARE's configuration (cmpc_fw/robot_config.hpp): translated from
// the simulator's (to_robot_config: the model, horizon, gait and solver, and the disturbance
// bounds of the simulated scenario, since a study knows its disturbance), or read from a firmware
// file (--fw-config, e.g. config/robot-nao.toml) which must agree with the simulator's horizon.
// Errors are sim::ConfigError naming the key.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "cmpc_fw/control_loop.hpp"
#include "cmpc_fw/robot_config.hpp"
#include "cmpc_sim/closed_loop.hpp"
#include "cmpc_sim/sim_config.hpp"
#include "cmpc_tools/planner_script.hpp"

namespace cmpc::sil {

struct PlantOptions {
  int accel_count = 1;          // accelerometers published, 1..4
  double noise = 0.0;           // m/s^2, std dev of Gaussian noise on each reading
  double bias[4] = {0.0, 0.0, 0.0, 0.0};  // m/s^2, added to sensor i
  double dropout = 0.0;         // probability that a sensor skips a period
  std::uint64_t seed = 1;
  bool supervisor = true;       // the node is also the supervisor: a heartbeat asking to walk
                                // every period (plant.supervisor = false: none)
};

struct HostConfig {
  sim::SimConfig sim;
  fw::RobotConfig robot;  // the firmware's configuration (translated from `sim`, or a firmware file)
  fw::LoopSettings loop;  // robot's LoopSettings for a double controller
  PlantOptions plant;
  // The planner node's scenario (sim.planner, [planner] / --set planner.*), built from the gait at
  // load: empty (scenario none) when the firmware walks its configured gait.
  tools::PlannerScript planner;
  bool has_planner() const { return planner.scenario != tools::PlannerScenario::None; }
};

// Keys: firmware.accel_sources (1..4), firmware.fusion_band (m/s^2), firmware.accel_limit,
// firmware.safe_after_stale_ms, firmware.overrun_limit, firmware.budget_us, firmware.base_id,
// firmware.start_enabled; plant.accel_count, plant.noise, plant.bias0..3, plant.dropout, plant.seed,
// plant.supervisor.
// The one controller the firmware runs: C2 for controller.kind = "c2", else C1 (the flight
// controller; "both", the simulator's default, compares the two and means C1 here).
sim::ControllerKind firmware_controller(const sim::SimConfig& c);

// The firmware's configuration for a simulator config: robot, horizon, gait, solver and the bounds
// the scenario resolves (sim::axis_params); the other sections keep the firmware's defaults. With a
// planner scenario the gait's source is the planner (gait.source = planner).
fw::RobotConfig to_robot_config(const sim::SimConfig& c);

// After a change of h.sim (a study's next scenario): the firmware's robot, horizon, bounds, gait and
// solver translated again (to_robot_config), its other sections (the firmware.* keys) kept, and
// h.loop derived again. The planner's script is not rebuilt.
void retranslate_from_sim(HostConfig& h);

// `fw_file` empty: the firmware side is to_robot_config(sim) with the firmware.* keys; else it is
// that firmware file (firmware.* keys are then refused: set them in the file), which must name
// the simulator's controller, N, n and T_c (and gait.source = planner for a planner scenario).
// A planner scenario's script is built from the firmware's gait; with run.duration = 0 the run
// lasts until planner.settle after the plan's last step (straight with plan_end continue: the
// configured walk's duration).
HostConfig load_host_config(const std::string& file, const std::vector<std::string>& sets,
                            const std::string& fw_file = std::string());
std::string host_keys_help();

}  // namespace cmpc::sil
