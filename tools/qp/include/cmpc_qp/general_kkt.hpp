// KKT residuals of a primal-dual point on a general sparse instance (the file's problem, not the
// solver's merged one), so the tool reports a residual that does not trust the solver's own.
#pragma once
#include <vector>

#include "cmpc/dual_active_set_solver.hpp"
#include "cmpc_qp/qp_text_format.hpp"

namespace cmpc::qpio {

struct GeneralKkt {
  double stationarity = 0.0;     // || P z + q + Aeq' lambda - mu ||_inf
  double primal = 0.0;           // max(|Aeq z - beq|_inf, bound violation)
  double complementarity = 0.0;  // max |mu_i| * distance of z_i to the bound mu_i acts on
  double dual_sign = 0.0;        // |mu_i| on a side with no bound (mu > 0 needs a finite lb, ...)
  double max() const;
};

// Sign convention of PrimalDual: mu_i > 0 acts on lb_i, mu_i < 0 on ub_i.
GeneralKkt general_kkt(const SparseQp& qp, const std::vector<double>& z,
                       const std::vector<double>& lambda, const std::vector<double>& mu);

// The solver's point in the file's layout: z = [U..., slacks], lambda per row, mu per variable
// (0 on slacks, which have no bounds).
struct ExpandedPoint {
  std::vector<double> z, lambda, mu;
};

template <typename T, int NMax>
ExpandedPoint expanded_point(const PrimalDual<T, NMax>& pd, const CondensedDescription& d) {
  ExpandedPoint p;
  const int nz = d.branches() * d.horizon;
  for (int i = 0; i < nz; ++i) {
    p.z.push_back(static_cast<double>(pd.z(i)));
    p.mu.push_back(static_cast<double>(pd.mu(i)));
  }
  if (d.soft)
    for (int b = 0; b < d.branches(); ++b) {
      p.z.push_back(static_cast<double>(pd.slack[b]));
      p.mu.push_back(0.0);
    }
  for (int r = 0; r < d.expanded_rows(); ++r) p.lambda.push_back(static_cast<double>(pd.lambda(r)));
  return p;
}

}  // namespace cmpc::qpio
