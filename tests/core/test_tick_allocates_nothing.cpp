// One tick's assembly and feasibility decision (ContingencyMpc / RegularMpc::assemble at N = 100,
// the paper's horizon) performs no heap allocation, seen two ways at run time: Eigen's run-time
// allocation switch, and a count of every malloc in the process (allocation_counter.cpp). Positive
// controls show both would see an allocation.
#include "eigen_heap_guard.hpp"  // first: it configures Eigen

#include <cstdint>
#include <cstdlib>
#include <vector>

#include "cmpc/mpc_formulation.hpp"
#include "cmpc/start_certificate.hpp"
#include "test_support.hpp"

#include <CppUTest/TestHarness.h>

namespace {

// Keeps an allocation observable, so the compiler cannot drop a new/delete pair.
void* volatile escaped = nullptr;

template <typename Formulation, typename T>
void check_tick_allocates_nothing(cmpc::TailMode tail) {
  Formulation f;
  CHECK(f.configure(cmpc_test::paper_params_x<T>(tail), cmpc::GaitParams<T>{}, cmpc::Axis::Y) == cmpc::Status::Ok);
  cmpc::CondensedQp<T, 100> qp;
  cmpc::TickTerms<T> terms;
  cmpc::AxisMeasurement<T> m;
  m.com = T(0.01);
  m.com_vel = T(0.05);
  m.surface_acc = T(0.3);  // outside the bounds: the violation path runs too
  cmpc::Status status[3];
  unsigned long allocations = 0;
  {
    cmpc_test::HeapGuard guard;
    status[0] = f.assemble(0, m, T(0), qp, terms);
    status[1] = f.assemble(57, m, T(0.02), qp, terms);
    f.make_fallback(qp);
    m.com = T(5);  // infeasible: the feasibility check's other branch
    status[2] = f.assemble(1000, m, T(0.02), qp, terms);
    allocations = guard.stop();
  }
  for (cmpc::Status s : status) CHECK(s == cmpc::Status::Ok);
  CHECK_FALSE(terms.feasibility.feasible);
  CHECK(cmpc_test::allocation_counter_installed());
  LONGS_EQUAL(0, allocations);
  LONGS_EQUAL(0, cmpc_test::eigen_asserts_seen());
}

}  // namespace

TEST_GROUP(TickAllocatesNothing){};

TEST(TickAllocatesNothing, ContingencyAssemblyDouble) {
  check_tick_allocates_nothing<cmpc::ContingencyMpc<double, 100, 1>, double>(cmpc::TailMode::Hold);
  check_tick_allocates_nothing<cmpc::ContingencyMpc<double, 100, 3>, double>(cmpc::TailMode::Truncated);
}

TEST(TickAllocatesNothing, ContingencyAssemblyFloat) {
  check_tick_allocates_nothing<cmpc::ContingencyMpc<float, 100, 1>, float>(cmpc::TailMode::Hold);
}

TEST(TickAllocatesNothing, RegularAssemblyDouble) {
  check_tick_allocates_nothing<cmpc::RegularMpc<double, 100>, double>(cmpc::TailMode::Hold);
  check_tick_allocates_nothing<cmpc::RegularMpc<double, 100>, double>(cmpc::TailMode::Truncated);
}

TEST(TickAllocatesNothing, RegularAssemblyFloat) {
  check_tick_allocates_nothing<cmpc::RegularMpc<float, 100>, float>(cmpc::TailMode::Hold);
}

TEST(TickAllocatesNothing, ConfigureAllocatesNothingEither) {
  cmpc::ContingencyMpc<double, 100, 1> c1;
  cmpc::RegularMpc<double, 100> c2;
  cmpc::Status s1, s2;
  unsigned long allocations = 0;
  {
    cmpc_test::HeapGuard guard;
    s1 = c1.configure(cmpc_test::paper_params_x<double>(), cmpc::GaitParams<double>{}, cmpc::Axis::X);
    s2 = c2.configure(cmpc_test::paper_params_x<double>(), cmpc::GaitParams<double>{}, cmpc::Axis::X);
    allocations = guard.stop();
  }
  CHECK(s1 == cmpc::Status::Ok);
  CHECK(s2 == cmpc::Status::Ok);
  LONGS_EQUAL(0, allocations);
  LONGS_EQUAL(0, cmpc_test::eigen_asserts_seen());
}

// The start certificate (contract section 11) at configure time: limits, bisections and the wait
// scan in fixed memory, double and float, a wait found and an impossible start.
template <typename T>
void check_certificate_allocates_nothing() {
  cmpc::AxisControllerParams<T> p = cmpc_test::paper_params_x<T>();
  p.bounds.a_min = T(-0.5);
  p.bounds.a_max = T(0.5);
  cmpc::StartState<T> far;
  far.com = T(0.05);
  cmpc::AxisStartCertificate<T> wait, impossible;
  cmpc::Status s1, s2;
  unsigned long allocations = 0;
  {
    cmpc_test::HeapGuard guard;
    s1 = cmpc::certify_axis_start<T, 100>(p, cmpc::GaitParams<T>{}, cmpc::Axis::X, 1, cmpc::StartState<T>{}, wait);
    s2 = cmpc::certify_axis_start<T, 100>(p, cmpc::GaitParams<T>{}, cmpc::Axis::X, 1, far, impossible);
    allocations = guard.stop();
  }
  CHECK(s1 == cmpc::Status::Ok);
  CHECK(s2 == cmpc::Status::Ok);
  CHECK(wait.wait.kind == cmpc::WaitKind::Wait);
  CHECK(impossible.wait.kind == cmpc::WaitKind::Impossible);
  LONGS_EQUAL(0, allocations);
  LONGS_EQUAL(0, cmpc_test::eigen_asserts_seen());
}

TEST(TickAllocatesNothing, StartCertificateAllocatesNothing) {
  check_certificate_allocates_nothing<double>();
  check_certificate_allocates_nothing<float>();
}

// The counters must be able to fail the tests above.
TEST_GROUP(AllocationCountersSeeAllocations){};

TEST(AllocationCountersSeeAllocations, MallocIsCounted) {
  unsigned long allocations = 0;
  {
    cmpc_test::HeapGuard guard;
    void* p = std::malloc(64);
    escaped = p;
    std::free(p);
    allocations = guard.stop();
  }
  CHECK(cmpc_test::allocation_counter_installed());
  LONGS_EQUAL(1, allocations);
}

TEST(AllocationCountersSeeAllocations, StdVectorIsCounted) {
  unsigned long allocations = 0;
  {
    cmpc_test::HeapGuard guard;
    std::vector<double> v(32, 1.0);
    escaped = v.data();
    allocations = guard.stop();
  }
  CHECK(allocations >= 1);
}

TEST(AllocationCountersSeeAllocations, DynamicEigenMatrixTripsEigensSwitch) {
  unsigned long allocations = 0;
  unsigned long asserts = 0;
  {
    cmpc_test::HeapGuard guard;
    Eigen::VectorXd v(32);
    escaped = v.data();
    allocations = guard.stop();
    asserts = cmpc_test::eigen_asserts_seen();
  }
  CHECK(asserts >= 1);
  CHECK(allocations >= 1);
  cmpc_test::reset_eigen_asserts();
}
