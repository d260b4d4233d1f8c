// operator delete for the deleting destructors of the HAL's polymorphic classes (CanBus and
// MonotonicClock have virtual destructors, so their vtables name a destructor that frees). The
// images never allocate (no operator new is linked, no heap exists), so nothing can reach these:
// if one ever runs it is a bug, handled as a fault (the port's cmpc_port_fault).
#include <cstddef>

#include "cmpc_hal/baremetal_port.h"

void operator delete(void*) noexcept { cmpc_port_fault(); }
void operator delete(void*, std::size_t) noexcept { cmpc_port_fault(); }
