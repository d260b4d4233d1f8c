// The dense reference of dense_reference.hpp. Written for obviousness, not speed.
#include "dense_reference.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <limits>

namespace cmpc_ref {
namespace {

using Mat = Eigen::MatrixXd;
using Vec = Eigen::VectorXd;
constexpr double kInf = std::numeric_limits<double>::infinity();

struct Problem {
  int n = 0, m = 0;
  Mat P, A;
  Vec q, b, lb, ub;
};

Problem load(const DenseQp& d) {
  Problem p;
  p.n = d.n;
  p.m = d.m;
  p.P = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(d.P.data(), d.n, d.n);
  p.A = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(d.A.data(), d.m, d.n);
  p.q = Eigen::Map<const Vec>(d.q.data(), d.n);
  p.b = Eigen::Map<const Vec>(d.b.data(), d.m);
  p.lb = Eigen::Map<const Vec>(d.lb.data(), d.n);
  p.ub = Eigen::Map<const Vec>(d.ub.data(), d.n);
  return p;
}

// ---- phase 1: bounded-variable primal simplex on  min 1'a  s.t.  A x + D a = b, lb <= x <= ub,
// a >= 0, started from every x at a finite bound (0 if free) and the artificials basic. ----------
bool phase1(const Problem& p, Vec& x, double& residual, std::string& note) {
  const int n = p.n, m = p.m, total = n + m;
  Vec val = Vec::Zero(total), lo(total), hi(total), cost = Vec::Zero(total), sign = Vec::Ones(m);
  for (int j = 0; j < n; ++j) {
    lo(j) = p.lb(j);
    hi(j) = p.ub(j);
    val(j) = std::isfinite(lo(j)) ? lo(j) : (std::isfinite(hi(j)) ? hi(j) : 0.0);
  }
  const Vec r = p.b - p.A * val.head(n);
  std::vector<int> basis(static_cast<std::size_t>(m));
  std::vector<char> basic(static_cast<std::size_t>(total), 0);
  for (int i = 0; i < m; ++i) {
    sign(i) = r(i) >= 0.0 ? 1.0 : -1.0;
    lo(n + i) = 0.0;
    hi(n + i) = kInf;
    cost(n + i) = 1.0;
    val(n + i) = std::fabs(r(i));
    basis[static_cast<std::size_t>(i)] = n + i;
    basic[static_cast<std::size_t>(n + i)] = 1;
  }
  auto column = [&](int j) -> Vec {
    if (j < n) return p.A.col(j);
    Vec c = Vec::Zero(m);
    c(j - n) = sign(j - n);
    return c;
  };
  const double tol = 1e-12;
  for (int iter = 0; iter < 50 * total + 100; ++iter) {
    Mat B(m, m);
    Vec cB(m);
    for (int i = 0; i < m; ++i) {
      B.col(i) = column(basis[static_cast<std::size_t>(i)]);
      cB(i) = cost(basis[static_cast<std::size_t>(i)]);
    }
    const Eigen::PartialPivLU<Mat> lu(B);
    const Vec y = B.transpose().partialPivLu().solve(cB);
    // Bland: the first improving non-basic variable enters.
    int enter = -1;
    double dir = 0.0;
    for (int j = 0; j < total && enter < 0; ++j) {
      if (basic[static_cast<std::size_t>(j)]) continue;
      const double d = cost(j) - y.dot(column(j));
      if (d < -tol && val(j) < hi(j)) { enter = j; dir = 1.0; }
      else if (d > tol && val(j) > lo(j)) { enter = j; dir = -1.0; }
    }
    if (enter < 0) {
      residual = val.tail(m).sum();
      x = val.head(n).cwiseMax(p.lb).cwiseMin(p.ub);
      return true;
    }
    const Vec w = lu.solve(column(enter));
    double theta = (std::isfinite(hi(enter)) && std::isfinite(lo(enter))) ? hi(enter) - lo(enter) : kInf;
    int leave = -1;
    for (int i = 0; i < m; ++i) {
      const int v = basis[static_cast<std::size_t>(i)];
      const double rate = -dir * w(i);
      double lim = kInf;
      if (rate < -1e-13 && std::isfinite(lo(v))) lim = (val(v) - lo(v)) / -rate;
      else if (rate > 1e-13 && std::isfinite(hi(v))) lim = (hi(v) - val(v)) / rate;
      if (!std::isfinite(lim)) continue;
      if (lim < 0.0) lim = 0.0;
      const bool tie = leave >= 0 && lim == theta && v < basis[static_cast<std::size_t>(leave)];
      if (lim < theta || tie) { theta = lim; leave = i; }
    }
    if (!std::isfinite(theta)) {
      note = "phase 1 unbounded (cannot happen: the objective is bounded below)";
      return false;
    }
    val(enter) += dir * theta;
    for (int i = 0; i < m; ++i) val(basis[static_cast<std::size_t>(i)]) += theta * (-dir * w(i));
    if (leave < 0) {
      val(enter) = dir > 0.0 ? hi(enter) : lo(enter);  // bound flip, no basis change
    } else {
      const int v = basis[static_cast<std::size_t>(leave)];
      val(v) = (-dir * w(leave)) < 0.0 ? lo(v) : hi(v);
      basic[static_cast<std::size_t>(v)] = 0;
      basic[static_cast<std::size_t>(enter)] = 1;
      basis[static_cast<std::size_t>(leave)] = enter;
    }
  }
  note = "phase 1 iteration cap";
  return false;
}

// ---- phase 2 ---------------------------------------------------------------------------------
enum : signed char { kFree = 0, kLower = 1, kUpper = -1, kFixed = 2 };

struct Eqp {
  bool ok = false;
  Vec xF;                 // solution on the free variables
  Vec lambda;             // multipliers of the used rows
  std::vector<int> rows;  // rows of A independent on the free set
};

// Rows of A restricted to `free` that are linearly independent (rank-revealing QR).
std::vector<int> independent_rows(const Mat& AF) {
  std::vector<int> rows;
  if (AF.rows() == 0) return rows;
  if (AF.cols() == 0) return rows;
  Eigen::ColPivHouseholderQR<Mat> qr(AF.transpose());
  qr.setThreshold(1e-10);
  const auto perm = qr.colsPermutation().indices();
  for (Eigen::Index k = 0; k < qr.rank(); ++k) rows.push_back(perm(k));
  return rows;
}

// Storage of the KKT systems, allocated once per solve: large per-step allocations are what makes
// a dense method slow under ASan (each one is an mmap).
struct Workspace {
  Mat K, LU;
  Vec rhs, sol, res;
  explicit Workspace(int dim) : K(dim, dim), LU(dim, dim), rhs(dim), sol(dim), res(dim) {}
};

// min 0.5 y'P_FF y + c'y s.t. A_rows,F y = e: the KKT system, LU and two refinement steps.
Eqp solve_eqp(const Problem& p, const std::vector<int>& F, const Vec& c, const Vec& e_full, Workspace& w) {
  Eqp out;
  const int f = static_cast<int>(F.size());
  Mat AF(p.m, f);
  for (int k = 0; k < f; ++k) AF.col(k) = p.A.col(F[static_cast<std::size_t>(k)]);
  out.rows = independent_rows(AF);
  const int r = static_cast<int>(out.rows.size());
  const int dim = f + r;
  if (dim == 0) {
    out.ok = true;
    return out;
  }
  auto K = w.K.topLeftCorner(dim, dim);
  auto rhs = w.rhs.head(dim);
  auto sol = w.sol.head(dim);
  auto res = w.res.head(dim);
  K.setZero();
  for (int a = 0; a < f; ++a) {
    for (int bb = 0; bb < f; ++bb) K(a, bb) = p.P(F[static_cast<std::size_t>(a)], F[static_cast<std::size_t>(bb)]);
    rhs(a) = -c(a);
  }
  for (int k = 0; k < r; ++k) {
    for (int a = 0; a < f; ++a) {
      K(f + k, a) = AF(out.rows[static_cast<std::size_t>(k)], a);
      K(a, f + k) = K(f + k, a);
    }
    rhs(f + k) = e_full(out.rows[static_cast<std::size_t>(k)]);
  }
  w.LU.topLeftCorner(dim, dim) = K;
  Eigen::Ref<Mat> lu_storage(w.LU.topLeftCorner(dim, dim));
  const Eigen::PartialPivLU<Eigen::Ref<Mat>> lu(lu_storage);  // factorises in place
  sol = lu.solve(rhs);
  for (int it = 0; it < 2; ++it) {
    res.noalias() = rhs - K * sol;
    sol += lu.solve(res);
  }
  res.noalias() = K * sol - rhs;
  const double scale = 1.0 + K.lpNorm<Eigen::Infinity>() * sol.lpNorm<Eigen::Infinity>() + rhs.lpNorm<Eigen::Infinity>();
  if (!sol.allFinite() || res.lpNorm<Eigen::Infinity>() > 1e-9 * scale) return out;  // singular
  out.xF = sol.head(f);
  out.lambda = sol.tail(r);
  out.ok = true;
  return out;
}

std::vector<int> free_set(const std::vector<signed char>& st) {
  std::vector<int> F;
  for (std::size_t i = 0; i < st.size(); ++i)
    if (st[i] == kFree) F.push_back(static_cast<int>(i));
  return F;
}

// Exact optimum of working set `st` (x on fixed variables at their bounds); multipliers of bounds
// signed as "side * mu >= 0 is right": returns the multiplier vector of every variable (0 free).
bool working_set_point(const Problem& p, const std::vector<signed char>& st, Vec& x, Vec& lambda_full,
                       Vec& mu, Workspace& w) {
  const std::vector<int> F = free_set(st);
  for (int i = 0; i < p.n; ++i)
    if (st[static_cast<std::size_t>(i)] != kFree) x(i) = st[static_cast<std::size_t>(i)] == kUpper ? p.ub(i) : p.lb(i);
  Vec xW = x;
  for (int i : F) xW(i) = 0.0;
  const Vec g = p.P * xW + p.q;
  Vec c(static_cast<Eigen::Index>(F.size()));
  for (std::size_t k = 0; k < F.size(); ++k) c(static_cast<Eigen::Index>(k)) = g(F[k]);
  const Vec e = p.b - p.A * xW;
  const Eqp s = solve_eqp(p, F, c, e, w);
  if (!s.ok) return false;
  for (std::size_t k = 0; k < F.size(); ++k) x(F[k]) = s.xF(static_cast<Eigen::Index>(k));
  lambda_full = Vec::Zero(p.m);
  for (std::size_t k = 0; k < s.rows.size(); ++k) lambda_full(s.rows[k]) = s.lambda(static_cast<Eigen::Index>(k));
  mu = p.P * x + p.q + p.A.transpose() * lambda_full;  // P x + q + A'lambda - mu = 0
  for (int i : F) mu(i) = 0.0;
  return true;
}

}  // namespace

double DenseQp::objective(const std::vector<double>& x) const {
  double f = 0.0;
  for (int i = 0; i < n; ++i) {
    double row = 0.0;
    for (int j = 0; j < n; ++j) row += P[static_cast<std::size_t>(i * n + j)] * x[static_cast<std::size_t>(j)];
    f += x[static_cast<std::size_t>(i)] * (0.5 * row + q[static_cast<std::size_t>(i)]);
  }
  return f;
}

RefResult solve_reference(const DenseQp& d) {
  RefResult res;
  const Problem p = load(d);
  Vec x(p.n);
  if (!phase1(p, x, res.phase1_residual, res.note)) return res;
  if (res.phase1_residual > 1e-11 * (1.0 + p.b.lpNorm<Eigen::Infinity>())) {
    res.status = RefStatus::Infeasible;
    return res;
  }
  // Working set: the point boxes for good, and every bound the phase-1 vertex sits on.
  std::vector<signed char> st(static_cast<std::size_t>(p.n), kFree);
  for (int i = 0; i < p.n; ++i) {
    if (p.lb(i) == p.ub(i)) {
      st[static_cast<std::size_t>(i)] = kFixed;
      x(i) = p.lb(i);
    } else if (x(i) == p.lb(i)) {
      st[static_cast<std::size_t>(i)] = kLower;
    } else if (x(i) == p.ub(i)) {
      st[static_cast<std::size_t>(i)] = kUpper;
    }
  }
  Workspace w(p.n + p.m);
  const int cap = 20 * p.n + 200;
  for (int iter = 0; iter <= cap; ++iter) {
    // Step: min over p of q(x + p) with A p = 0 and p = 0 on the working set.
    const std::vector<int> F = free_set(st);
    const Vec g = p.P * x + p.q;
    Vec c(static_cast<Eigen::Index>(F.size()));
    for (std::size_t k = 0; k < F.size(); ++k) c(static_cast<Eigen::Index>(k)) = g(F[k]);
    const Eqp s = solve_eqp(p, F, c, Vec::Zero(p.m), w);
    if (!s.ok) {
      res.note = "singular equality-constrained step";
      return res;
    }
    const double step = F.empty() ? 0.0 : s.xF.lpNorm<Eigen::Infinity>();
    if (step <= 1e-12 * (1.0 + x.lpNorm<Eigen::Infinity>())) {
      Vec lam, mu, xs = x;
      if (!working_set_point(p, st, xs, lam, mu, w)) {
        res.note = "singular working set";
        return res;
      }
      // The most negative "side * mu" leaves the working set; none: optimal.
      int worst = -1;
      double worst_v = -1e-12 * (1.0 + g.lpNorm<Eigen::Infinity>());
      for (int i = 0; i < p.n; ++i) {
        const signed char side = st[static_cast<std::size_t>(i)];
        if (side != kLower && side != kUpper) continue;
        const double v = side * mu(i);
        if (v < worst_v) { worst_v = v; worst = i; }
      }
      if (worst < 0) {
        res.status = RefStatus::Optimal;
        res.x.assign(xs.data(), xs.data() + xs.size());
        res.objective = d.objective(res.x);
        return res;
      }
      st[static_cast<std::size_t>(worst)] = kFree;
      ++res.iterations;
      continue;
    }
    // Ratio test against the bounds of the free variables; the first blocking one joins.
    double alpha = 1.0;
    int block = -1;
    signed char side = kFree;
    for (std::size_t k = 0; k < F.size(); ++k) {
      const int i = F[k];
      const double pi = s.xF(static_cast<Eigen::Index>(k));
      if (pi < 0.0 && std::isfinite(p.lb(i))) {
        const double a = std::fmax(0.0, (p.lb(i) - x(i)) / pi);
        if (a < alpha) { alpha = a; block = i; side = kLower; }
      } else if (pi > 0.0 && std::isfinite(p.ub(i))) {
        const double a = std::fmax(0.0, (p.ub(i) - x(i)) / pi);
        if (a < alpha) { alpha = a; block = i; side = kUpper; }
      }
    }
    for (std::size_t k = 0; k < F.size(); ++k) x(F[k]) += alpha * s.xF(static_cast<Eigen::Index>(k));
    if (block >= 0) {
      st[static_cast<std::size_t>(block)] = side;
      x(block) = side == kLower ? p.lb(block) : p.ub(block);
      ++res.iterations;
    }
  }
  res.note = "phase 2 iteration cap";
  return res;
}

RefResult solve_by_enumeration(const DenseQp& d) {
  RefResult res;
  const Problem p = load(d);
  if (p.n > 10) {
    res.note = "enumeration is for n <= 10";
    return res;
  }
  long long combos = 1;
  for (int i = 0; i < p.n; ++i) combos *= 3;
  Workspace w(p.n + p.m);
  bool found = false;
  double best = kInf;
  Vec best_x;
  for (long long code = 0; code < combos; ++code) {
    std::vector<signed char> st(static_cast<std::size_t>(p.n));
    long long c = code;
    bool valid = true;
    for (int i = 0; i < p.n; ++i, c /= 3) {
      const int digit = static_cast<int>(c % 3);
      const signed char s = digit == 0 ? kFree : (digit == 1 ? kLower : kUpper);
      if (s == kLower && !std::isfinite(p.lb(i))) valid = false;
      if (s == kUpper && !std::isfinite(p.ub(i))) valid = false;
      if (p.lb(i) == p.ub(i) && s != kLower) valid = false;  // a point box: only "at lb"
      st[static_cast<std::size_t>(i)] = s;
    }
    if (!valid) continue;
    Vec x = Vec::Zero(p.n), lam, mu;
    if (!working_set_point(p, st, x, lam, mu, w)) continue;
    const double tol = 1e-9 * (1.0 + x.lpNorm<Eigen::Infinity>());
    if ((p.A * x - p.b).lpNorm<Eigen::Infinity>() > tol) continue;
    bool kkt = true;
    for (int i = 0; i < p.n && kkt; ++i) {
      const signed char s = st[static_cast<std::size_t>(i)];
      if (s == kFree) kkt = x(i) >= p.lb(i) - tol && x(i) <= p.ub(i) + tol;
      else if (p.lb(i) != p.ub(i)) kkt = s * mu(i) >= -1e-9 * (1.0 + mu.lpNorm<Eigen::Infinity>());
    }
    if (!kkt) continue;
    std::vector<double> xv(x.data(), x.data() + x.size());
    const double f = d.objective(xv);
    if (!found || f < best) {
      found = true;
      best = f;
      best_x = x;
    }
  }
  res.status = found ? RefStatus::Optimal : RefStatus::Infeasible;
  if (found) {
    res.x.assign(best_x.data(), best_x.data() + best_x.size());
    res.objective = best;
  }
  return res;
}

}  // namespace cmpc_ref
