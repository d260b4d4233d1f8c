// Stability-constraint weights A (contract section 4, paper eq. 10): the discretised
// omega * int e^{-omega tau} over each slice, with the chosen tail.
#pragma once
#include <Eigen/Core>
#include <cmath>

#include "cmpc/disturbance_envelope.hpp"

namespace cmpc {

// A_i = (1 - e^{-omega dt}) e^{-omega i dt}; with Hold, A_{N-1} += e^{-omega T_c} so that sum A = 1.
template <typename T, int NMax>
void stability_weights(T omega, T dt, int horizon, TailMode tail, Eigen::Matrix<T, NMax, 1>& A) {
  const T decay = std::exp(-omega * dt);
  const T first = -std::expm1(-omega * dt);
  T factor = T(1);
  for (int i = 0; i < horizon; ++i) {
    A(i) = first * factor;
    factor *= decay;
  }
  for (int i = horizon; i < NMax; ++i) A(i) = T(0);
  if (tail == TailMode::Hold) A(horizon - 1) += std::exp(-omega * dt * T(horizon));
}

}  // namespace cmpc
