// The configuration of the host executables (cmpc-fw, cmpc-plant, cmpc-sil, cmpc-replay): the
// simulator's TOML file and --set keys (tools/sim's load_config), plus two sections of their own
// given only with --set: firmware.* (the loop's settings) and plant.* (the plant node's
// accelerometers). Errors are sim::ConfigError naming the key.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "cmpc_fw/control_loop.hpp"
#include "cmpc_sim/closed_loop.hpp"
#include "cmpc_sim/sim_config.hpp"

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
  fw::LoopSettings loop;  // axis parameters filled from `sim` (bounds resolved against the scenario)
  PlantOptions plant;
};

// Keys: firmware.accel_sources (1..4), firmware.fusion_band (m/s^2), firmware.accel_limit,
// firmware.safe_after_stale_ms, firmware.overrun_limit, firmware.budget_us, firmware.base_id,
// firmware.start_enabled; plant.accel_count, plant.noise, plant.bias0..3, plant.dropout, plant.seed,
// plant.supervisor.
// The one controller the firmware runs: C2 for controller.kind = "c2", else C1 (the flight
// controller; "both", the simulator's default, compares the two and means C1 here).
sim::ControllerKind firmware_controller(const sim::SimConfig& c);

HostConfig load_host_config(const std::string& file, const std::vector<std::string>& sets);
std::string host_keys_help();

}  // namespace cmpc::sil
