// The simulated plant (contract section 7): the tools' one RK4 LIP plant, cmpc_tools/lip_plant.hpp.
#pragma once
#include "cmpc_tools/lip_plant.hpp"

namespace cmpc::sim {
using cmpc::tools::integrate_tick;
using cmpc::tools::PlantState;
}  // namespace cmpc::sim
