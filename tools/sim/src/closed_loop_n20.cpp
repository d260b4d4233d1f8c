// Closed loop at horizon N = 20 (one translation unit per horizon keeps builds parallel).
#include "closed_loop_impl.hpp"

static_assert(cmpc::tools::is_supported_horizon(20), "listed in cmpc_tools/horizons.hpp");
CMPC_SIM_INSTANTIATE_HORIZON(20)
