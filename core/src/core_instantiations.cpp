// Instantiates the core's templates with -fno-exceptions -fno-rtti, float and double, at every
// horizon N and contingency length n of the one list (cmpc/supported_sizes.hpp) that the tools
// dispatch over, so that a core header that needs the heap, exceptions or RTTI fails the build
// instead of a bare-metal port.
#include "cmpc/axis_controller.hpp"
#include "cmpc/start_certificate.hpp"
#include "cmpc/supported_sizes.hpp"

namespace cmpc {

#define CMPC_INSTANTIATE_CONTINGENCY(N, n)                                  \
  template class AxisControllerT<ContingencyMpc<double, N, n>, double, N>; \
  template class AxisControllerT<ContingencyMpc<float, N, n>, float, N>;

#define CMPC_INSTANTIATE_START_CERTIFICATE(T, N)                                                           \
  template Status certify_axis_start<T, N>(const AxisControllerParams<T>&, const GaitParams<T>&, Axis, int,    \
                                           const StartState<T>&, AxisStartCertificate<T>&);

#define CMPC_INSTANTIATE_HORIZON(N)                               \
  CMPC_FOR_EACH_COUPLED(CMPC_INSTANTIATE_CONTINGENCY, N)          \
  template class AxisControllerT<RegularMpc<double, N>, double, N>; \
  template class AxisControllerT<RegularMpc<float, N>, float, N>;   \
  template class DualActiveSetSolver<double, N>;                  \
  template class DualActiveSetSolver<float, N>;                    \
  CMPC_INSTANTIATE_START_CERTIFICATE(double, N)                   \
  CMPC_INSTANTIATE_START_CERTIFICATE(float, N)

CMPC_FOR_EACH_HORIZON(CMPC_INSTANTIATE_HORIZON)

#undef CMPC_INSTANTIATE_HORIZON
#undef CMPC_INSTANTIATE_CONTINGENCY
#undef CMPC_INSTANTIATE_START_CERTIFICATE

}  // namespace cmpc
