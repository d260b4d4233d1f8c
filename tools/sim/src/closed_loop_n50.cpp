// Closed loop at horizon N = 50 (one translation unit per horizon keeps builds parallel).
#include "closed_loop_impl.hpp"

static_assert(cmpc::tools::is_supported_horizon(50), "listed in cmpc_tools/horizons.hpp");
CMPC_SIM_INSTANTIATE_HORIZON(50)
