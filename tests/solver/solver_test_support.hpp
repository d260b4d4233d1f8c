// Helpers of the solver suites: the expanded problem written out densely from the contract's
// formulas (independently of tools/qp's expansion), a KKT checker on it, and failure reports in the
// QP text format so that any failing instance can be replayed with `cmpc-qp solve FILE`.
#pragma once
#include <cmath>
#include <limits>
#include <cstdio>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "cmpc/dual_active_set_solver.hpp"
#include "cmpc/feasibility.hpp"
#include "cmpc/stability_constraint.hpp"
#include "cmpc_qp/general_kkt.hpp"
#include "cmpc_qp/qp_text_format.hpp"
#include "reference/dense_reference.hpp"

namespace solver_test {

using cmpc::CondensedQp;
using cmpc::ControllerKind;
using cmpc::PrimalDual;
using cmpc::SolveResult;
using cmpc::SolveStatus;
using cmpc::WarmStart;

inline std::size_t sz(int i) { return static_cast<std::size_t>(i); }

// Contract section 6 (and 8 when soft), expanded: z = [U_u; U_l] (C1) or U (C2), then the slacks.
// P = per branch diff_weight * C'C + h0 e0 e0' with C the (N-1) x N first difference, formed
// explicitly and multiplied out, so that a mistake in the solver's or the writer's shortcut shows.
template <typename T, int NMax>
cmpc_ref::DenseQp dense_expansion(const CondensedQp<T, NMax>& qp) {
  const int N = qp.horizon, B = qp.branches();
  const int nc = qp.kind == ControllerKind::Contingency ? qp.coupled : 0;
  const int nz = B * N, ns = qp.soft ? B : 0, n = nz + ns, m = nc + B;
  cmpc_ref::DenseQp d;
  d.n = n;
  d.m = m;
  d.P.assign(sz(n * n), 0.0);
  d.q.assign(sz(n), 0.0);
  d.A.assign(sz(m * n), 0.0);
  d.b.assign(sz(m), 0.0);
  d.lb.assign(sz(n), -INFINITY);
  d.ub.assign(sz(n), INFINITY);
  const double dw = static_cast<double>(qp.diff_weight);
  for (int bch = 0; bch < B; ++bch) {
    const int o = bch * N;
    for (int r = 0; r + 1 < N; ++r)      // row r of C: -1 at r, +1 at r + 1
      for (int i = r; i <= r + 1; ++i)
        for (int j = r; j <= r + 1; ++j) {
          const double ci = i == r ? -1.0 : 1.0, cj = j == r ? -1.0 : 1.0;
          d.P[sz((o + i) * n + o + j)] += dw * ci * cj;
        }
    d.P[sz(o * n + o)] += static_cast<double>(qp.h0);
    d.q[sz(o)] = static_cast<double>(qp.q0);
    for (int i = 0; i < N; ++i) {
      d.lb[sz(o + i)] = static_cast<double>(qp.lb(i));
      d.ub[sz(o + i)] = static_cast<double>(qp.ub(i));
      d.A[sz((nc + bch) * n + o + i)] = static_cast<double>(qp.A(i));
    }
    d.b[sz(nc + bch)] = static_cast<double>(qp.rhs[bch]);
    if (qp.soft) {
      d.P[sz((nz + bch) * n + nz + bch)] = 2.0 * static_cast<double>(qp.rho);  // rho s^2
      d.A[sz((nc + bch) * n + nz + bch)] = 1.0;
    }
  }
  for (int r = 0; r < nc; ++r) {
    d.A[sz(r * n + r)] = 1.0;
    d.A[sz(r * n + N + r)] = -1.0;
  }
  return d;
}

// The one host KKT checker (tools/qp general_kkt), applied to the dense problem: P's upper triangle
// and A's nonzeros as triplets. Residuals in PrimalDual's convention:
// P z + q + A' lambda - mu = 0; mu_i > 0 acts on lb_i, mu_i < 0 on ub_i.
using Kkt = cmpc::qpio::GeneralKkt;
inline Kkt dense_kkt(const cmpc_ref::DenseQp& d, const std::vector<double>& z,
                     const std::vector<double>& lambda, const std::vector<double>& mu) {
  cmpc::qpio::SparseQp s;
  s.n = d.n;
  s.m = d.m;
  for (int i = 0; i < d.n; ++i)
    for (int j = i; j < d.n; ++j)
      if (d.P[sz(i * d.n + j)] != 0.0) s.P.push_back({i, j, d.P[sz(i * d.n + j)]});
  for (int r = 0; r < d.m; ++r)
    for (int j = 0; j < d.n; ++j)
      if (d.A[sz(r * d.n + j)] != 0.0) s.Aeq.push_back({r, j, d.A[sz(r * d.n + j)]});
  s.q = d.q;
  s.beq = d.b;
  s.lb = d.lb;
  s.ub = d.ub;
  return cmpc::qpio::general_kkt(s, z, lambda, mu);
}

// Size of the data, for scale-aware tolerances: max(1, |P z|, |q|).
inline double gradient_scale(const cmpc_ref::DenseQp& d, const std::vector<double>& z) {
  double s = 1.0;
  for (int i = 0; i < d.n; ++i) {
    double g = 0.0;
    for (int j = 0; j < d.n; ++j) g += std::fabs(d.P[sz(i * d.n + j)] * z[sz(j)]);
    s = std::fmax(s, std::fmax(g, std::fabs(d.q[sz(i)])));
  }
  return s;
}

// sum |P_ij x_i x_j| + |q_i x_i|: what evaluating the objective at x rounds against.
inline double quadratic_terms(const cmpc_ref::DenseQp& d, const std::vector<double>& x) {
  double s = 0.0;
  for (int i = 0; i < d.n; ++i) {
    for (int j = 0; j < d.n; ++j) s += 0.5 * std::fabs(d.P[sz(i * d.n + j)] * x[sz(i)] * x[sz(j)]);
    s += std::fabs(d.q[sz(i)] * x[sz(i)]);
  }
  return s;
}

// |P x + q|_1: the first-order sensitivity of the objective to a change of x (inf-norm).
inline double gradient_l1(const cmpc_ref::DenseQp& d, const std::vector<double>& x) {
  double s = 0.0;
  for (int i = 0; i < d.n; ++i) {
    double g = d.q[sz(i)];
    for (int j = 0; j < d.n; ++j) g += d.P[sz(i * d.n + j)] * x[sz(j)];
    s += std::fabs(g);
  }
  return s;
}

// The solver's point in the expanded layout (slacks appended).
template <typename T, int NMax>
cmpc::qpio::ExpandedPoint point_of(const cmpc::DualActiveSetSolver<T, NMax>& solver,
                                   const CondensedQp<T, NMax>& qp) {
  auto pd = std::make_unique<PrimalDual<T, NMax>>();
  solver.primal_dual(*pd);
  return cmpc::qpio::expanded_point(*pd, cmpc::qpio::describe(qp));
}

// Scaled KKT residuals against verify_solve's tolerances (stationarity 1e-9 * scale, primal 1e-10,
// complementarity 1e-10 * scale, dual sign 1e-10): <= 1 passes.
inline double kkt_tolerance_ratio(const Kkt& k, double scale) {
  return std::fmax(std::fmax(k.stationarity / (1e-9 * scale), k.primal / 1e-10),
                   std::fmax(k.complementarity / (1e-10 * scale), k.dual_sign / 1e-10));
}

// The independent KKT residual of `solver`'s point on the expanded `qp`, scaled (<= 1 passes).
template <typename T, int NMax>
double kkt_ratio(const cmpc::DualActiveSetSolver<T, NMax>& solver, const CondensedQp<T, NMax>& qp) {
  const cmpc_ref::DenseQp dense = dense_expansion(qp);
  const cmpc::qpio::ExpandedPoint pt = point_of(solver, qp);
  return kkt_tolerance_ratio(dense_kkt(dense, pt.z, pt.lambda, pt.mu), gradient_scale(dense, pt.z));
}

inline double inf_dist(const std::vector<double>& a, const std::vector<double>& b) {
  double d = a.size() == b.size() ? 0.0 : INFINITY;
  for (std::size_t i = 0; i < a.size() && i < b.size(); ++i) d = std::fmax(d, std::fabs(a[i] - b[i]));
  return d;
}

// Writes `qp` (with the reference's x/obj when given) to "<name>.qp" in the working directory and
// prints the path and the text, so that the instance can be replayed: cmpc-qp solve <name>.qp.
template <typename T, int NMax>
std::string report_instance(const std::string& name, const CondensedQp<T, NMax>& qp,
                            const cmpc_ref::RefResult* ref = nullptr) {
  const std::string path = name + ".qp";
  std::ofstream f(path);
  cmpc::qpio::QpFileWriter w(f);
  std::string err;
  const bool have_ref = ref != nullptr && ref->status == cmpc_ref::RefStatus::Optimal;
  if (!w.write(0, 0.0, qp, &err, have_ref ? &ref->x : nullptr, have_ref ? &ref->objective : nullptr))
    std::printf("  (could not write %s: %s)\n", path.c_str(), err.c_str());
  f.close();
  std::ifstream in(path);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::printf("  replay: cmpc-qp solve %s\n%s", path.c_str(), text.size() < 20000 ? text.c_str() : "  (file too long to print)\n");
  return path;
}

inline const char* ref_status(cmpc_ref::RefStatus s) {
  return s == cmpc_ref::RefStatus::Optimal ? "optimal" : (s == cmpc_ref::RefStatus::Infeasible ? "infeasible" : "failed");
}

// One solve checked against everything independent of the solver: the dense reference's verdict
// and optimum, the closed-form verdict, and the KKT residuals on the expanded problem (also
// compared with the solver's own report). Tolerances (double) as stated in the campaign:
// solution 1e-8 (inf-norm; soft QPs 1e-8 * max(1, rho / 4e6), see below), objective 1e-10 relative (floor 1e-6, plus |grad f|_1 * dist),
// stationarity 1e-9 * scale, primal 1e-10, complementarity 1e-10 * scale, own report within
// 1e-9 * scale of the independent one; scale = max(1, |Pz|, |q|).
struct Verified {
  std::string error;  // empty: all agree
  SolveResult<double> result{};
  cmpc_ref::RefResult ref{};
  Kkt kkt{};
  double dist = 0.0, obj_rel = 0.0, kkt_ratio = 0.0, kkt_diff = 0.0;
  std::vector<double> z;  // the solver's point (expanded), when optimal
};

template <int NMax>
Verified verify_solve(const CondensedQp<double, NMax>& qp, cmpc::DualActiveSetSolver<double, NMax>& solver,
                      WarmStart warm = WarmStart::Cold) {
  Verified v;
  const cmpc_ref::DenseQp dense = dense_expansion(qp);
  v.result = solver.solve(qp, warm);
  v.ref = cmpc_ref::solve_reference(dense);
  const cmpc::FeasibilityReport<double> cf = cmpc::check_feasibility(qp);
  const SolveResult<double>& r = v.result;
  char buf[320];
  if (v.ref.status == cmpc_ref::RefStatus::Failed) {
    v.error = "reference failed: " + v.ref.note;
    return v;
  }
  const bool ref_feasible = v.ref.status == cmpc_ref::RefStatus::Optimal;
  if (r.status != SolveStatus::Optimal && r.status != SolveStatus::Infeasible) {
    std::snprintf(buf, sizeof buf, "solver status %s (reference %s, closed form %s)", cmpc::to_string(r.status),
                  ref_status(v.ref.status), cf.feasible ? "feasible" : "infeasible");
    v.error = buf;
    return v;
  }
  const bool solver_feasible = r.status == SolveStatus::Optimal;
  // On the boundary to rounding (a hand-made rhs exactly at the end of the reachable interval) the
  // closed form's verdict depends on its summation order; the campaign keeps 1e-7 away from it.
  double box_scale = 1.0;
  for (int i = 0; i < qp.horizon; ++i) box_scale = std::fmax(box_scale, std::fmax(std::fabs(qp.lb(i)), std::fabs(qp.ub(i))));
  const bool on_boundary = std::fabs(cf.margin) <= 1e-14 * box_scale;
  if (solver_feasible != ref_feasible || (cf.feasible != ref_feasible && !on_boundary)) {
    std::snprintf(buf, sizeof buf, "verdicts differ: solver %s, reference %s, closed form %s (margin %.3g)",
                  cmpc::to_string(r.status), ref_status(v.ref.status), cf.feasible ? "feasible" : "infeasible",
                  cf.margin);
    v.error = buf;
    return v;
  }
  if (!solver_feasible) return v;
  const cmpc::qpio::ExpandedPoint pt = point_of(solver, qp);
  v.z = pt.z;
  v.kkt = dense_kkt(dense, pt.z, pt.lambda, pt.mu);
  const Kkt& k = v.kkt;
  const double scale = gradient_scale(dense, pt.z);
  v.dist = inf_dist(pt.z, v.ref.x);
  const double f = dense.objective(pt.z);
  // Two points `dist` apart have objectives up to |grad f|_1 dist apart (the gradient does not
  // vanish at a constrained optimum): allowed on top of the relative tolerance.
  // And evaluating 0.5 x'Px + q'x itself rounds: its terms |P_ij x_i x_j| are much larger than the
  // objective when the plan sits far from the origin (positions ~0.1 m, differences ~1e-4 m), so a
  // few ulps of their sum are allowed too.
  const double obj_scale = std::fmax(std::fabs(v.ref.objective), 1e-6) + 1e10 * gradient_l1(dense, v.ref.x) * v.dist +
                           1e10 * 64 * std::numeric_limits<double>::epsilon() * quadratic_terms(dense, v.ref.x);
  v.obj_rel = std::fmax(std::fabs(f - v.ref.objective), std::fabs(r.objective - v.ref.objective)) / obj_scale;
  v.kkt_ratio = kkt_tolerance_ratio(k, scale);
  v.kkt_diff = std::fmax(std::fmax(std::fabs(k.stationarity - r.kkt.stationarity), std::fabs(k.primal - r.kkt.primal)),
                         std::fabs(k.complementarity - r.kkt.complementarity)) / scale;
  // The fallback's conditioning grows with rho (slack weight vs. the difference weight): two correct
  // solvers agree only to ~eps * rho / diff_weight there. 1e-8 holds up to the contract's rho at
  // w_prev = 0 (1e6 * 4); larger rho (w_prev > 0 raises max diag P) loosens it in proportion.
  // Measured: 2.6e-8 at rho = 9e7 (campaign seed 1, index 19713), every KKT residual < 1e-12.
  const double x_tol = qp.soft ? 1e-8 * std::fmax(1.0, qp.rho / 4e6) : 1e-8;
  if (!(v.dist <= x_tol) || !(v.obj_rel <= 1e-10) || !(v.kkt_ratio <= 1.0) || !(v.kkt_diff <= 1e-9)) {
    std::snprintf(buf, sizeof buf,
                  "disagreement: dist %.3g, objective rel %.3g, KKT stat %.3g primal %.3g compl %.3g dual %.3g "
                  "(scale %.3g; solver says %.3g %.3g %.3g)",
                  v.dist, v.obj_rel, k.stationarity, k.primal, k.complementarity, k.dual_sign, scale,
                  r.kkt.stationarity, r.kkt.primal, r.kkt.complementarity);
    v.error = buf;
  }
  return v;
}

// A small QP of the family with the paper's stability weights (omega 6.1425, T_c 1 s, hold tail),
// boxes [lo, hi] on every slice and rhs 0: the starting point of the hand-made cases.
template <int NMax>
void simple_qp(CondensedQp<double, NMax>& qp, ControllerKind kind, int N, int coupled = 1, double lo = -0.01,
               double hi = 0.01) {
  qp = CondensedQp<double, NMax>{};
  qp.kind = kind;
  qp.horizon = N;
  qp.coupled = kind == ControllerKind::Contingency ? coupled : 0;
  cmpc::stability_weights<double, NMax>(std::sqrt(9.81 / 0.26), 1.0 / N, N, cmpc::TailMode::Hold, qp.A);
  for (int i = 0; i < N; ++i) {
    qp.lb(i) = lo;
    qp.ub(i) = hi;
  }
  qp.rhs[0] = qp.rhs[1] = 0.0;
}

}  // namespace solver_test
