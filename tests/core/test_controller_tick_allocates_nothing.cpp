// The whole controller tick (assembly, feasibility, solve, and the soft fallback when the hard QP
// is infeasible), and reset()'s solve of the start-up plan, perform no heap allocation:
// AxisControllerT at the paper's N = 100, watched by
// Eigen's run-time switch and the process-wide malloc count of allocation_counter.cpp (whose
// positive controls are in test_tick_allocates_nothing.cpp).
#include "eigen_heap_guard.hpp"  // first: it configures Eigen

#include <cmath>
#include <cstdint>

#include "cmpc/axis_controller.hpp"
#include "test_support.hpp"

#include <CppUTest/TestHarness.h>

namespace {

template <typename Controller, typename T>
void check_ticks_allocate_nothing() {
  static Controller controller;  // static: solver workspace of a few kB
  CHECK(controller.configure(cmpc_test::paper_params_x<T>(), cmpc::GaitParams<T>{}, cmpc::Axis::X) ==
        cmpc::Status::Ok);
  cmpc::AxisTickOutput<T> out[4];
  cmpc::Status status[4];
  cmpc::AxisMeasurement<T> m;
  unsigned long allocations = 0;
  {
    cmpc_test::HeapGuard guard;
    controller.reset();                         // solves the start-up plan
    status[0] = controller.tick(0, m, out[0]);  // warm from it
    controller.reset(cmpc::StartFrom::Cold);
    status[1] = controller.tick(0, m, out[1]);  // cold start
    m.surface_acc = T(0.02);
    status[2] = controller.tick(1, m, out[2]);  // warm start
    m.com = T(3);                               // far outside every box: fallback
    status[3] = controller.tick(2, m, out[3]);
    allocations = guard.stop();
  }
  for (cmpc::Status s : status) CHECK(s == cmpc::Status::Ok);
  CHECK(out[0].feasible());
  CHECK(out[1].feasible());
  CHECK(out[2].feasible());
  CHECK(out[3].fallback());
  CHECK(cmpc_test::allocation_counter_installed());
  LONGS_EQUAL(0, allocations);
  LONGS_EQUAL(0, cmpc_test::eigen_asserts_seen());
}

// A planner's queue (contract section 12): filling it, a re-plan, advancing it and a tick from it.
template <typename Controller, typename T>
void check_queue_ticks_allocate_nothing() {
  static Controller controller;
  CHECK(controller.configure(cmpc_test::paper_params_x<T>(), cmpc::GaitParams<T>{}, cmpc::Axis::Y) ==
        cmpc::Status::Ok);
  cmpc::AxisTickOutput<T> out;
  cmpc::AxisMeasurement<T> m;
  cmpc::FootstepQueue<T> q;
  cmpc::FootstepPlan<T> plan;
  bool filled = false;
  cmpc::PlanStatus replanned = cmpc::PlanStatus::Inconsistent;
  cmpc::Status status[2] = {cmpc::Status::NotConfigured, cmpc::Status::NotConfigured};
  unsigned long allocations = 0;
  {
    cmpc_test::HeapGuard guard;
    filled = controller.formulation().planned_queue(0, q);
    status[0] = controller.tick(0, q, m, out);
    // Replace from the second queued step (not started at t = 0.01) with the same steps.
    plan.first_index = q.step(1).index;
    plan.start_time = q.start_of(1);
    plan.count = q.count() - 1;
    plan.complete = true;
    for (int i = 0; i < plan.count; ++i) plan.steps[i] = q.step(i + 1);
    replanned = q.replan(plan, T(0.01));
    q.advance(T(0.3));
    status[1] = controller.tick(30, q, m, out);
    allocations = guard.stop();
  }
  CHECK(filled);
  CHECK(replanned == cmpc::PlanStatus::Accepted);
  for (cmpc::Status s : status) CHECK(s == cmpc::Status::Ok);
  LONGS_EQUAL(0, allocations);
  LONGS_EQUAL(0, cmpc_test::eigen_asserts_seen());
}

}  // namespace

TEST_GROUP(ControllerTickAllocatesNothing){};

TEST(ControllerTickAllocatesNothing, FromAFootstepQueueDouble) {
  check_queue_ticks_allocate_nothing<cmpc::ContingencyAxisController<double, 100, 1>, double>();
}
TEST(ControllerTickAllocatesNothing, FromAFootstepQueueFloat) {
  check_queue_ticks_allocate_nothing<cmpc::RegularAxisController<float, 100>, float>();
}

TEST(ControllerTickAllocatesNothing, ContingencyDouble) {
  check_ticks_allocate_nothing<cmpc::ContingencyAxisController<double, 100, 1>, double>();
}
TEST(ControllerTickAllocatesNothing, ContingencyFloat) {
  check_ticks_allocate_nothing<cmpc::ContingencyAxisController<float, 100, 1>, float>();
}
TEST(ControllerTickAllocatesNothing, RegularDouble) {
  check_ticks_allocate_nothing<cmpc::RegularAxisController<double, 100>, double>();
}
TEST(ControllerTickAllocatesNothing, RegularFloat) {
  check_ticks_allocate_nothing<cmpc::RegularAxisController<float, 100>, float>();
}
