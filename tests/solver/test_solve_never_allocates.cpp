// solve() and primal_dual() never touch the heap, whatever the outcome (optimal, infeasible, soft,
// iteration limit, invalid; cold and warm; double and float). Every malloc-family call of this
// executable goes through the counting wrappers below (the link uses -Wl,--wrap=malloc,...), and
// CppUTest's operator new allocates with malloc, so `new` is counted too; the first test proves
// that the counter sees both, so the others can fail.
#include <cstddef>
#include <cstdlib>
#include <memory>

#include "cmpc_qp/qp_family.hpp"
#include "solver_test_support.hpp"

// Last: CppUTest redefines `new` for its leak detector.
#include <CppUTest/TestHarness.h>

namespace {
volatile std::size_t g_allocations = 0;
}

extern "C" {
void* __real_malloc(std::size_t);
void* __real_calloc(std::size_t, std::size_t);
void* __real_realloc(void*, std::size_t);
void* __real_aligned_alloc(std::size_t, std::size_t);
int __real_posix_memalign(void**, std::size_t, std::size_t);
void* __wrap_malloc(std::size_t n) {
  g_allocations = g_allocations + 1;
  return __real_malloc(n);
}
void* __wrap_calloc(std::size_t a, std::size_t b) {
  g_allocations = g_allocations + 1;
  return __real_calloc(a, b);
}
void* __wrap_realloc(void* p, std::size_t n) {
  g_allocations = g_allocations + 1;
  return __real_realloc(p, n);
}
void* __wrap_aligned_alloc(std::size_t a, std::size_t n) {
  g_allocations = g_allocations + 1;
  return __real_aligned_alloc(a, n);
}
int __wrap_posix_memalign(void** p, std::size_t a, std::size_t n) {
  g_allocations = g_allocations + 1;
  return __real_posix_memalign(p, a, n);
}
}

using namespace solver_test;

TEST_GROUP(NoHeap){};

TEST(NoHeap, TheCounterSeesMallocAndNew) {
  const std::size_t before = g_allocations;
  void* p = std::malloc(16);
  CHECK_TRUE(g_allocations > before);
  std::free(p);
  const std::size_t mid = g_allocations;
  auto* q = new int(3);
  CHECK_TRUE(g_allocations > mid);
  delete q;
}

namespace {

template <typename T, int NMax>
void solve_all_outcomes_without_allocating() {
  auto solver = std::make_unique<cmpc::DualActiveSetSolver<T, NMax>>();
  auto qp = std::make_unique<CondensedQp<T, NMax>>();
  auto pd = std::make_unique<cmpc::PrimalDual<T, NMax>>();
  cmpc::qpio::FamilyOptions opt;
  opt.horizon_min = NMax / 2;
  opt.horizon_max = NMax;
  opt.p_infeasible = 0.3;
  opt.p_soft = 0.3;
  int seen[5] = {0, 0, 0, 0, 0};
  for (std::uint64_t i = 0; i < 300; ++i) {
    const cmpc::qpio::FamilyInstance inst = cmpc::qpio::generate_instance(cmpc::qpio::instance_seed(5, i), opt);
    std::string err;
    CHECK_TRUE(cmpc::qpio::to_condensed(inst.qp, *qp, &err));
    if (i % 10 == 7) qp->A(0) = T(-1);                            // invalid
    solver->settings().max_iterations = i % 10 == 3 ? 1 : 200;    // iteration limit
    const WarmStart warm = i % 3 == 0 ? WarmStart::Cold : (i % 3 == 1 ? WarmStart::Shifted : WarmStart::Unshifted);
    const std::size_t before = g_allocations;
    const cmpc::SolveResult<T> r = solver->solve(*qp, warm);
    solver->primal_dual(*pd);
    const T z0 = solver->zmp_command();
    const std::size_t after = g_allocations;
    (void)z0;
    CHECK_EQUAL_TEXT(before, after, inst.label.c_str());
    seen[static_cast<int>(r.status)]++;
  }
  // Every outcome but NumericalFailure was exercised.
  for (int s = 0; s < 4; ++s) CHECK_TRUE(seen[s] > 0);
}

}  // namespace

TEST(NoHeap, SolveAndPrimalDualNeverAllocateDouble) { solve_all_outcomes_without_allocating<double, 100>(); }
TEST(NoHeap, SolveAndPrimalDualNeverAllocateFloat) { solve_all_outcomes_without_allocating<float, 100>(); }
