// Counts the process's heap allocations (malloc, calloc, realloc, the aligned variants and, through
// them, operator new) while counting is on. Single-threaded use.
#pragma once

namespace cmpc_test {

void start_counting_allocations();
// Returns the number of allocations since start_counting_allocations().
unsigned long stop_counting_allocations();
// False if the counting hook could not be installed: a test must then fail, not pass vacuously.
bool allocation_counter_installed();

// Eigen assertions seen since the last reset (see eigen_heap_guard.hpp).
void note_eigen_assert(const char* what);
unsigned long eigen_asserts_seen();
void reset_eigen_asserts();

}  // namespace cmpc_test
