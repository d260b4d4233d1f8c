// The loop core compiles for a bare-metal Cortex-M7 (arm-none-eabi, no OS, no exceptions, no RTTI,
// EIGEN_NO_MALLOC): a float C1 for a single-precision FPU and a double C2. Compile-only (the
// protocol's definitions come from its own library at link time): a test that the headers use
// nothing hosted.
#include "cmpc_fw/control_loop.hpp"

template class cmpc::fw::ControlLoop<cmpc::ContingencyAxisController<float, 100, 1>>;
template class cmpc::fw::ControlLoop<cmpc::RegularAxisController<double, 100>>;
