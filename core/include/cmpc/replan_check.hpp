// A re-plan checked by the closed form (contract sections 8 and 12): the plan is applied to a copy
// of the queue, and kept only when tick k's boxes from it leave every axis's hard QP feasible from
// that axis's measurement. Otherwise the queue keeps its previous plan and the answer is
// Infeasible. No allocation: the copy is a FootstepQueue, the QP the caller's scratch.
#pragma once
#include <cstdint>

#include "cmpc/condensed_qp.hpp"
#include "cmpc/footstep_queue.hpp"
#include "cmpc/mpc_formulation.hpp"

namespace cmpc {

// One axis as the check sees it: its formulation, what tick k measured, and its z_prev.
template <typename Formulation, typename T>
struct ReplanAxis {
  const Formulation* formulation = nullptr;
  AxisMeasurement<T> measurement{};
  T z_prev = T(0);
};

template <typename Formulation, typename T, int Capacity, int PlanCapacity, int N>
[[nodiscard]] PlanStatus replan_checked(FootstepQueue<T, Capacity>& queue,
                                        const FootstepPlan<T, PlanCapacity>& plan, T now,
                                        std::int64_t k, const ReplanAxis<Formulation, T> (&axes)[2],
                                        CondensedQp<T, N>& scratch) {
  FootstepQueue<T, Capacity> next = queue;
  const PlanStatus st = next.replan(plan, now);
  if (st != PlanStatus::Accepted) return st;
  for (const ReplanAxis<Formulation, T>& a : axes) {
    if (a.formulation == nullptr) return PlanStatus::Inconsistent;
    TickTerms<T> terms;
    if (a.formulation->assemble(k, next, a.measurement, a.z_prev, scratch, terms) != Status::Ok)
      return PlanStatus::Inconsistent;
    if (!terms.feasibility.feasible) return PlanStatus::Infeasible;
  }
  queue = next;
  return PlanStatus::Accepted;
}

// The same rule with the axes' controllers as the judges (AxisControllerT::feasible_with: each
// assembles into its own QP, no scratch) and the caller's `candidate` as the copy, for a loop that
// keeps its stack small (`plan` may be any type FootstepQueue::replan reads, e.g. a view of a wire
// format). `candidate` holds the new plan's queue afterwards, whatever the answer.
template <typename Controller, typename T, int Capacity, typename Plan>
[[nodiscard]] PlanStatus replan_checked(FootstepQueue<T, Capacity>& queue, FootstepQueue<T, Capacity>& candidate,
                                        const Plan& plan, T now, std::int64_t k,
                                        Controller (&axes)[2], const AxisMeasurement<T> (&measurements)[2]) {
  candidate = queue;
  const PlanStatus st = candidate.replan(plan, now);
  if (st != PlanStatus::Accepted) return st;
  for (int a = 0; a < 2; ++a) {
    bool feasible = false;
    if (axes[a].feasible_with(k, candidate, measurements[a], feasible) != Status::Ok)
      return PlanStatus::Inconsistent;
    if (!feasible) return PlanStatus::Infeasible;
  }
  queue = candidate;
  return PlanStatus::Accepted;
}

}  // namespace cmpc
