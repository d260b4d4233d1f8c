// Two ways to see every allocation, one per build:
//  - under AddressSanitizer, ASan owns malloc and offers hooks that see each allocation;
//  - otherwise this executable defines malloc and friends, forwarding to glibc's own entry points.
// Replacing malloc rather than operator new avoids clashing with the operator new that CppUTest's
// leak detector defines, and still sees operator new, which allocates through malloc.
#include "allocation_counter.hpp"

#include <cerrno>
#include <cstddef>

namespace {
bool counting = false;
unsigned long allocations = 0;
unsigned long eigen_asserts = 0;
void count_one() {
  if (counting) ++allocations;
}
}  // namespace

#if defined(__SANITIZE_ADDRESS__)
// libasan's interface (gcc ships the library but not this header).
extern "C" int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void*, std::size_t),
                                                         void (*free_hook)(const volatile void*));

namespace {
void on_malloc(const volatile void*, std::size_t) { count_one(); }
void on_free(const volatile void*) {}
// ASan ignores a hook pair with a null member, so both are given.
const bool hooks_installed = __sanitizer_install_malloc_and_free_hooks(on_malloc, on_free) != 0;
}  // namespace

bool cmpc_test::allocation_counter_installed() { return hooks_installed; }

#else

extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);

void* malloc(std::size_t size) noexcept {
  count_one();
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) noexcept {
  count_one();
  return __libc_calloc(count, size);
}
void* realloc(void* p, std::size_t size) noexcept {
  count_one();
  return __libc_realloc(p, size);
}
void free(void* p) noexcept { __libc_free(p); }
void* memalign(std::size_t alignment, std::size_t size) noexcept {
  count_one();
  return __libc_memalign(alignment, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) noexcept {
  count_one();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) noexcept {
  count_one();
  void* p = __libc_memalign(alignment, size);
  if (p == nullptr) return ENOMEM;
  *out = p;
  return 0;
}
}

bool cmpc_test::allocation_counter_installed() { return true; }

#endif

void cmpc_test::start_counting_allocations() {
  allocations = 0;
  counting = true;
}

unsigned long cmpc_test::stop_counting_allocations() {
  counting = false;
  return allocations;
}

void cmpc_test::note_eigen_assert(const char*) { ++eigen_asserts; }
unsigned long cmpc_test::eigen_asserts_seen() { return eigen_asserts; }
void cmpc_test::reset_eigen_asserts() { eigen_asserts = 0; }
