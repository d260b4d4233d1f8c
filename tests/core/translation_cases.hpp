// A tick QP and the same tick moved by c in S (state, z_prev and boxes), shared by the translation
// suites. The state is drawn so that the DCM lies where the boxes can reach it, so that most
// cases are feasible.
#pragma once
#include <cstdint>

#include "cmpc/mpc_formulation.hpp"
#include "test_support.hpp"

namespace cmpc_test {

template <typename T, int N>
struct TranslationCase {
  std::int64_t tick = 0;
  T c = T(0);        // shift, m
  T z_prev = T(0);   // of the original problem; the moved one has z_prev + c
  cmpc::CondensedQp<T, N> qp{}, moved{};
  cmpc::TickTerms<T> terms{}, moved_terms{};
  cmpc::Status status = cmpc::Status::Ok;  // first failing assemble, if any
};

template <typename Formulation, typename T, int N>
TranslationCase<T, N> make_translation_case(const Formulation& f, Random& rng) {
  TranslationCase<T, N> tc;
  tc.tick = rng.integer(0, 150);
  cmpc::AxisMeasurement<T> m;
  m.com_vel = T(rng.uniform(-0.3, 0.3));
  m.surface_acc = T(rng.uniform(-0.06, 0.06));
  // DCM at the boxes' weighted centre plus the mean b, then a little off it.
  tc.status = f.assemble(tc.tick, m, T(0), tc.qp, tc.terms);
  if (tc.status != cmpc::Status::Ok) return tc;
  T centre = T(0);
  for (int i = 0; i < N; ++i) centre += tc.qp.A(i) * (tc.qp.lb(i) + tc.qp.ub(i)) / T(2);
  m.com = centre + (tc.terms.b[0] + tc.terms.b[1]) / T(2) - m.com_vel / f.omega() +
          T(rng.uniform(-0.002, 0.002));
  tc.z_prev = tc.qp.lb(0) + T(rng.unit()) * (tc.qp.ub(0) - tc.qp.lb(0));
  tc.c = T(rng.uniform(-3.0, 3.0));

  tc.status = f.assemble(tc.tick, m, tc.z_prev, tc.qp, tc.terms);
  if (tc.status != cmpc::Status::Ok) return tc;
  cmpc::AxisMeasurement<T> m_moved = m;
  m_moved.com = m.com + tc.c;
  tc.status = f.assemble(tc.tick, m_moved, T(tc.z_prev + tc.c), tc.moved, tc.moved_terms);
  // The plan's boxes are fixed in S: move them by hand.
  for (int i = 0; i < N; ++i) {
    tc.moved.lb(i) += tc.c;
    tc.moved.ub(i) += tc.c;
  }
  return tc;
}

}  // namespace cmpc_test
