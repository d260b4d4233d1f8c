// Linear inverted pendulum on a moving surface (contract section 1, paper eq. 1-4), per axis, in the
// surface frame S: xdd_c = omega^2 (x_c - x_z) - a.
#pragma once
#include "cmpc/numeric.hpp"
#include "cmpc/status.hpp"

namespace cmpc {

template <typename T>
struct LipParams {
  T g = T(9.81);  // m/s^2
  T l = T(0.26);  // COM height, m (NAO)
};

template <typename T>
class LipModel {
 public:
  [[nodiscard]] Status configure(const LipParams<T>& p) {
    if (!is_finite(p.g) || !is_finite(p.l) || p.g <= T(0) || p.l <= T(0)) return Status::InvalidModel;
    params_ = p;
    omega_ = std::sqrt(p.g / p.l);
    return Status::Ok;
  }
  T omega() const { return omega_; }
  const LipParams<T>& params() const { return params_; }

  // Divergent component of motion (DCM), xi = x_c + xd_c / omega.
  T dcm(T com, T com_vel) const { return com + com_vel / omega_; }
  // Effective ZMP x_e = x_z + a / omega^2.
  T effective_zmp(T zmp, T surface_acc) const { return zmp + surface_acc / (omega_ * omega_); }
  // COM acceleration in S.
  T com_acc(T com, T zmp, T surface_acc) const { return omega_ * omega_ * (com - zmp) - surface_acc; }

 private:
  LipParams<T> params_{};
  T omega_ = T(0);
};

}  // namespace cmpc
