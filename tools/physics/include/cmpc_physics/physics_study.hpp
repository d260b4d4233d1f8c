// Table II in physics: per kind (amplitude, frequency), axis and controller, one walk up the margin
// grid (contract section 9's margin scenario) in the physics loop, each run judged by both criteria
// (the contract's first infeasible tick, the physical failure), beside the LIP study's own search
// (cmpc-sim's closed loop, tools/sim margins.hpp) on the same grid and gait.
#pragma once
#include <cstdio>
#include <string>
#include <vector>

#include "cmpc_physics/physics_config.hpp"
#include "cmpc_sim/margins.hpp"

namespace cmpc::physics {

struct PhysicsMarginRow {
  sim::MarginKind kind = sim::MarginKind::Amplitude;
  Axis axis = Axis::X;
  sim::ControllerKind controller = sim::ControllerKind::Contingency;
  sim::MarginGrid grid;
  sim::MarginSearchResult lip;       // the LIP closed loop, contract criterion (the LIP study)
  sim::MarginSearchResult contract;  // the physics loop, contract criterion
  sim::MarginSearchResult physical;  // the physics loop, physical criterion
  std::string first_physical_failure;  // its kind and detail
  double seconds = 0.0;
};

// The grid: the config's margins.* (full), or a CI-sized one (amplitude every 0.1 m/s^2 from 0.1,
// frequency every 0.25 Hz from 0.25 Hz, the same upper limits). The walk stops when both physics
// criteria have failed.
// kinds: amplitude, frequency or both (the sensitivity study walks the amplitude only).
enum class MarginKinds { Both, Amplitude, Frequency };
std::vector<PhysicsMarginRow> run_physics_margins(const PhysicsConfig& base, bool full, std::FILE* progress,
                                                  MarginKinds kinds = MarginKinds::Both);
void write_physics_margins_csv(const std::string& path, const std::vector<PhysicsMarginRow>& rows);
std::string physics_margins_markdown(const std::vector<PhysicsMarginRow>& rows);

// Re-derives the firmware's axis parameters from c.host.sim (its scenario's bounds), as
// sil::load_host_config does: after the scenario changed.
void refresh_loop_settings(PhysicsConfig& c);

}  // namespace cmpc::physics
