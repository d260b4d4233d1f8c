// Helpers shared by the core suites: a reproducible random source and the paper's parameters.
#pragma once
#include <cmath>
#include <cstdint>

#include "cmpc/mpc_formulation.hpp"
#include "cmpc_tools/splitmix64.hpp"

namespace cmpc_test {

// A reproducible random source: a failing instance is reproduced from its seed and index alone.
using Random = cmpc::tools::SplitMix64;

// The paper's x-axis controller parameters (contract sections 1-4): NAO, T_c = 1 s, j = +-1 m/s^3,
// the sine scenario's bounds.
template <typename T>
cmpc::AxisControllerParams<T> paper_params_x(cmpc::TailMode tail = cmpc::TailMode::Hold) {
  cmpc::AxisControllerParams<T> p;
  p.model.g = T(9.81);
  p.model.l = T(0.26);
  p.horizon_time = T(1);
  p.tail = tail;
  p.w_prev = T(0);
  p.bounds.a_min = T(-0.04);
  p.bounds.a_max = T(0.04);
  p.bounds.j_min = T(-1);
  p.bounds.j_max = T(1);
  return p;
}

}  // namespace cmpc_test
