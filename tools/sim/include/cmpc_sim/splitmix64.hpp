// The `random` scenario's generator (contract section 9): splitmix64, shared with the test campaigns.
#pragma once
#include "cmpc_tools/splitmix64.hpp"

namespace cmpc::sim {
using SplitMix64 = cmpc::tools::SplitMix64;
}  // namespace cmpc::sim
