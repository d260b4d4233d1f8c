// cmpc-physics's run: the firmware loop (firmware/, unchanged) and the physics node in one process,
// in lock-step over the in-memory bus with a FakeClock, exactly as cmpc-sil runs its LIP plant node:
// tick k publishes the plant at t_k, runs one firmware tick, applies the setpoint and advances the
// physics to t_{k+1} in 1 ms steps. Both failure criteria are reported: the contract's (the first
// tick whose hard QP is infeasible, per axis) and the physical one (legged_plant.hpp).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "cmpc_fw/control_loop.hpp"
#include "cmpc_physics/legged_plant.hpp"
#include "cmpc_physics/physics_config.hpp"
#include "cmpc_sil/plant_node.hpp"
#include "cmpc_sim/closed_loop.hpp"

namespace cmpc::physics {

struct PhysicsRunOptions {
  bool record = true;          // keep the 1 ms samples and the tick records
  std::string out_dir;         // empty: nothing written
  bool stop_at_contract_failure = false;  // sweeps of the contract criterion only
};

struct PhysicsRunResult {
  sim::ControllerKind controller = sim::ControllerKind::Contingency;
  std::vector<sim::AxisRunResult> runs;  // x, y: the firmware's ticks, the contract's failure
  PhysicalFailure physical;
  PlantStats stats;
  std::vector<PhysicsSample> samples;
  std::int64_t ticks_planned = 0, ticks_run = 0;
  std::uint64_t hash = 0;
  fw::LoopCounters loop{};
  sil::PlantCounters node{};
  std::uint16_t flags_seen = 0;
  std::vector<std::string> files;
  // The contract's failure: the earliest first-infeasible tick over both axes.
  bool contract_failed() const;
  double contract_fail_time() const;
};

// Throws std::runtime_error on an unsupported horizon, a configuration the loop refuses, a model
// MuJoCo refuses or an output that cannot be written.
PhysicsRunResult run_physics(const PhysicsConfig& c, sim::ControllerKind id, const PhysicsRunOptions& o);

// physics.csv: one row per 1 ms step (legged_plant.hpp's PhysicsSample), complete or absent.
void write_physics_csv(const std::string& path, const std::vector<PhysicsSample>& s, int legs);
// summary.txt: key = value lines of both criteria and the plant's statistics.
std::string summary_text(const PhysicsConfig& c, const PhysicsRunResult& r);

}  // namespace cmpc::physics
