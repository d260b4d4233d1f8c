// Status codes of the core. Every function that can fail returns one; nothing in core throws.
#pragma once
#include <cstdint>

namespace cmpc {

enum class Status : std::uint8_t {
  Ok = 0,
  NotConfigured,          // a method was called before a successful configure()
  InvalidModel,           // g or l not positive and finite
  InvalidHorizon,         // T_c (hence dt) not positive and finite, or N/n out of range
  InvalidBounds,          // a_min > a_max, j_min >= 0, j_max <= 0, or a non-finite bound
  InvalidGait,            // non-positive foot size or phase duration, steps < 1, ...
  InvalidWeight,          // w_prev < 0 or rho_scale <= 0, or non-finite
  NonFiniteInput,         // NaN or infinity in a tick's measurement or previous ZMP
  InvalidProblem,         // a QP description that breaks its own invariants (lb > ub, sizes)
};

constexpr const char* to_string(Status s) {
  switch (s) {
    case Status::Ok: return "ok";
    case Status::NotConfigured: return "not configured";
    case Status::InvalidModel: return "invalid model (g and l must be positive and finite)";
    case Status::InvalidHorizon: return "invalid horizon (T_c must be positive and finite, 1 <= n <= N)";
    case Status::InvalidBounds: return "invalid disturbance bounds (need a_min <= a_max, j_min < 0 < j_max, finite)";
    case Status::InvalidGait: return "invalid gait (foot size, durations and stride must be finite, sizes and T_ss positive, steps >= 1)";
    case Status::InvalidWeight: return "invalid weight (w_prev >= 0 and rho_scale > 0, finite)";
    case Status::NonFiniteInput: return "non-finite input at a tick";
    case Status::InvalidProblem: return "invalid QP description";
  }
  return "unknown status";
}

}  // namespace cmpc
