// Instantiates the core's templates with -fno-exceptions -fno-rtti, float and double, at the
// horizons the tools support, so that a core header that needs the heap, exceptions or RTTI fails
// the build instead of a bare-metal port.
#include "cmpc/axis_controller.hpp"

namespace cmpc {
template class AxisControllerT<ContingencyMpc<double, 100, 1>, double, 100>;
template class AxisControllerT<ContingencyMpc<float, 100, 1>, float, 100>;
template class AxisControllerT<RegularMpc<double, 100>, double, 100>;
template class AxisControllerT<RegularMpc<float, 100>, float, 100>;
template class DualActiveSetSolver<double, 100>;
template class DualActiveSetSolver<float, 100>;
}  // namespace cmpc
