// Closed loop at horizon N = 50 (one translation unit per horizon keeps builds parallel).
#include "closed_loop_impl.hpp"

CMPC_SIM_INSTANTIATE_HORIZON(50)
