// operator delete for the deleting destructors of the HAL's polymorphic classes (CanBus and
// MonotonicClock have virtual destructors, so their vtables name a destructor that frees). The
// image never allocates (no operator new is linked, no heap exists), so nothing can reach these:
// if one ever runs it is a bug, reported as exit status 253.
#include <cstddef>

#include "cmpc_bm/semihosting.hpp"

void operator delete(void*) noexcept {
  cmpc::bm::semihost_write0("# fault: operator delete called\n");
  cmpc::bm::semihost_exit(0xFD);
}

void operator delete(void*, std::size_t) noexcept {
  cmpc::bm::semihost_write0("# fault: operator delete called\n");
  cmpc::bm::semihost_exit(0xFD);
}
