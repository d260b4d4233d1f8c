// What a command will cost, estimated from its configuration before it starts (ticks, memory,
// time), and the limit beyond which it is refused unless --allow-large is given. The time model
// is measured on the reference machine (tools/sim/README.md, "Limits"): one closed-loop tick costs
// about kTickBaseSeconds + kTickPerNSeconds * N, per worker.
#pragma once
#include <string>

#include "cmpc_sim/sim_config.hpp"

namespace cmpc::sim {

enum class Command { Run, Margins, Map, Report };
const char* to_string(Command c);

inline constexpr double kTickBaseSeconds = 10e-6;
inline constexpr double kTickPerNSeconds = 0.15e-6;
inline constexpr double kMaxEstimatedSeconds = 3600.0;          // refused beyond, without --allow-large
inline constexpr double kMaxEstimatedBytes = 2e9;              // 2 GB
inline constexpr double kAnnounceSeconds = 10.0;                // estimates above are printed

struct RunCost {
  double ticks = 0.0;    // closed-loop ticks in all, upper bound (a margin search may stop early)
  double bytes = 0.0;    // largest memory held at once, estimated
  double seconds = 0.0;  // wall time on `workers` threads
  std::string key;       // the key that drives the cost most (named in a refusal)
};

RunCost estimate_cost(const SimConfig& c, Command cmd, int workers);
// "4.2e+06 ticks, ~1.2 min, ~35 MB"
std::string describe(const RunCost& cost);
// Throws ConfigError(cost.key) when the cost is beyond the limits and !allow_large.
void check_cost(const RunCost& cost, bool allow_large);

// What core's configure() would refuse, said with the key that causes it (ConfigError). Keys are
// checked one by one in sim_config.cpp; the disturbance bounds combine a given and a scenario bound.
void check_core_accepts(const SimConfig& c, Axis axis, const SurfaceMotion& motion);
// The same for the configuration's own scenario on every axis, before a command writes anything.
void check_core_accepts(const SimConfig& c);

}  // namespace cmpc::sim
