#include "cmpc_qp/general_kkt.hpp"

#include <cmath>

namespace cmpc::qpio {

double GeneralKkt::max() const {
  double m = stationarity;
  if (primal > m) m = primal;
  if (complementarity > m) m = complementarity;
  if (dual_sign > m) m = dual_sign;
  return m;
}

GeneralKkt general_kkt(const SparseQp& qp, const std::vector<double>& z,
                       const std::vector<double>& lambda, const std::vector<double>& mu) {
  GeneralKkt k;
  const auto n = static_cast<std::size_t>(qp.n), m = static_cast<std::size_t>(qp.m);
  std::vector<double> grad(qp.q), row(m, 0.0);
  for (const Triplet& e : qp.P) {  // the file holds the upper triangle: mirror it
    const auto i = static_cast<std::size_t>(e.row), j = static_cast<std::size_t>(e.col);
    grad[i] += e.value * z[j];
    if (i != j) grad[j] += e.value * z[i];
  }
  for (const Triplet& e : qp.Aeq) {
    const auto i = static_cast<std::size_t>(e.row), j = static_cast<std::size_t>(e.col);
    grad[j] += e.value * lambda[i];
    row[i] += e.value * z[j];
  }
  for (std::size_t r = 0; r < m; ++r) k.primal = std::fmax(k.primal, std::fabs(row[r] - qp.beq[r]));
  for (std::size_t i = 0; i < n; ++i) {
    k.stationarity = std::fmax(k.stationarity, std::fabs(grad[i] - mu[i]));
    k.primal = std::fmax(k.primal, std::fmax(qp.lb[i] - z[i], z[i] - qp.ub[i]));
    if (mu[i] == 0.0) continue;
    const double bound = mu[i] > 0.0 ? qp.lb[i] : qp.ub[i];
    if (!std::isfinite(bound)) k.dual_sign = std::fmax(k.dual_sign, std::fabs(mu[i]));
    else k.complementarity = std::fmax(k.complementarity, std::fabs(mu[i] * (z[i] - bound)));
  }
  return k;
}

}  // namespace cmpc::qpio
