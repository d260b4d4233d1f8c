// An independent reference for the tick QP, for tests only: dense, textbook, slow.
//   minimise 0.5 x'Px + q'x  s.t.  A x = b,  lb <= x <= ub   (bounds may be infinite)
// Phase 1: the bounded-variable primal simplex (Bland's rule) on min sum(artificials); a positive
// optimum is the infeasibility verdict. Phase 2: the primal active-set method (Nocedal & Wright,
// Algorithm 16.3) from the phase-1 vertex, each step an equality-constrained QP solved on the full
// KKT system of the free variables with a dense LU and iterative refinement; the answer is polished
// by solving the final working set's KKT system for x itself. It knows nothing of the CMPC
// structure: P need only be positive definite on the null space of the equality rows.
//
// Built in its own library without EIGEN_NO_MALLOC (it uses dynamic matrices) and with -O2 even in
// Debug builds (its cost is cubic per iteration). Its interface has no Eigen types, so no translation
// unit of the solver's tests ever instantiates a dynamic Eigen matrix.
#pragma once
#include <string>
#include <vector>

namespace cmpc_ref {

struct DenseQp {
  int n = 0, m = 0;
  std::vector<double> P;  // n x n, row-major, symmetric
  std::vector<double> q;
  std::vector<double> A;  // m x n, row-major
  std::vector<double> b;
  std::vector<double> lb, ub;
  double objective(const std::vector<double>& x) const;
};

enum class RefStatus { Optimal, Infeasible, Failed };

struct RefResult {
  RefStatus status = RefStatus::Failed;
  std::vector<double> x;
  double objective = 0.0;
  int iterations = 0;             // phase-2 active-set changes
  double phase1_residual = 0.0;   // sum of the artificials at the phase-1 optimum
  std::string note;               // why Failed
};

// The primal active-set reference.
RefResult solve_reference(const DenseQp& qp);

// Exhaustive enumeration of working sets (every variable free, at lb or at ub), n <= 10: the
// KKT point of the convex problem is the optimum; no KKT point means infeasible. A check of the
// reference itself on small instances.
RefResult solve_by_enumeration(const DenseQp& qp);

}  // namespace cmpc_ref
