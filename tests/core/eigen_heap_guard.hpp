// Include first, before anything that includes Eigen. Turns Eigen's allocation check into a
// run-time switch that records instead of aborting, so that it works with NDEBUG too and a test
// can show it fires.
#pragma once
#ifdef EIGEN_CORE_H
#error "eigen_heap_guard.hpp must be included before Eigen"
#endif

// Core's EIGEN_NO_MALLOC forbids every allocation at compile time and takes precedence over the
// run-time switch in Eigen's Memory.h, so it gives way here; this file alone then decides.
#undef EIGEN_NO_MALLOC
#define EIGEN_RUNTIME_NO_MALLOC
#include "allocation_counter.hpp"
#define eigen_assert(x) ((x) ? static_cast<void>(0) : ::cmpc_test::note_eigen_assert(#x))

#include <Eigen/Core>

namespace cmpc_test {

// While alive: Eigen may not allocate and every allocation is counted.
class HeapGuard {
 public:
  HeapGuard() {
    reset_eigen_asserts();
    Eigen::internal::set_is_malloc_allowed(false);
    start_counting_allocations();
  }
  ~HeapGuard() { stop(); }
  // Ends the guarded region; returns the allocations it saw (the same on a second call).
  unsigned long stop() {
    if (active_) {
      allocations_ = stop_counting_allocations();
      Eigen::internal::set_is_malloc_allowed(true);
      active_ = false;
    }
    return allocations_;
  }
  HeapGuard(const HeapGuard&) = delete;
  HeapGuard& operator=(const HeapGuard&) = delete;

 private:
  bool active_ = true;
  unsigned long allocations_ = 0;
};

}  // namespace cmpc_test
