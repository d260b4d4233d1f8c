// The "cmpc-qp 2" text format: expansion, recognition, writing and parsing (see the header).
#include "cmpc_qp/qp_text_format.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <istream>
#include <limits>
#include <map>
#include <ostream>
#include <sstream>
#include <string_view>
#include <utility>

namespace cmpc::qpio {
namespace {

using Key = std::pair<int, int>;
using EntryMap = std::map<Key, double>;

std::string num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

bool fail(std::string* error, std::string message) {
  if (error) *error = std::move(message);
  return false;
}

std::size_t sz(int i) { return static_cast<std::size_t>(i); }

// Explicit zeros carry no structure: the writer never writes them and recognition ignores them.
EntryMap to_map(const std::vector<Triplet>& t) {
  EntryMap m;
  for (const Triplet& e : t)
    if (e.value != 0.0) m[{e.row, e.col}] = e.value;
  return m;
}

bool has_duplicate(const std::vector<Triplet>& t) {
  std::map<Key, int> seen;
  for (const Triplet& e : t)
    if (!seen.emplace(Key{e.row, e.col}, 0).second) return true;
  return false;
}

double get(const EntryMap& m, int i, int j) {
  const auto it = m.find({i, j});
  return it == m.end() ? 0.0 : it->second;
}

std::string entry(const char* name, int i, int j) {
  return std::string(name) + "(" + std::to_string(i) + "," + std::to_string(j) + ")";
}

// First entry where the given map and the expected one differ, as a message.
bool same_entries(const char* name, const EntryMap& given, const EntryMap& expected,
                  const char* what, std::string* error) {
  auto report = [&](Key k, double g, double e) {
    return fail(error, entry(name, k.first, k.second) + " = " + num(g) +
                           " does not fit the CMPC structure (expected " + num(e) + ": " + what +
                           ")");
  };
  for (const auto& [k, v] : given) {
    const double e = get(expected, k.first, k.second);
    if (v != e) return report(k, v, e);
  }
  for (const auto& [k, v] : expected)
    if (given.find(k) == given.end()) return report(k, 0.0, v);
  return true;
}

bool same_vector(const char* name, const std::vector<double>& given,
                 const std::vector<double>& expected, const char* what, std::string* error) {
  for (std::size_t i = 0; i < given.size() && i < expected.size(); ++i)
    if (given[i] != expected[i])
      return fail(error, std::string(name) + "[" + std::to_string(i) + "] = " + num(given[i]) +
                             " does not fit the CMPC structure (expected " + num(expected[i]) +
                             ": " + what + ")");
  return true;
}

}  // namespace

double SparseQp::objective(const std::vector<double>& z) const {
  double f = 0.0;
  for (const Triplet& e : P) {
    const double v = e.value * z[sz(e.row)] * z[sz(e.col)];
    f += e.row == e.col ? 0.5 * v : v;  // an off-diagonal upper entry stands for two
  }
  for (int i = 0; i < n; ++i) f += q[sz(i)] * z[sz(i)];
  return f;
}

// ---- expansion ------------------------------------------------------------------------------------

bool expand(const CondensedDescription& d, SparseQp& out, std::string* error) {
  const int N = d.horizon;
  if (N < 1) return fail(error, "horizon must be at least 1");
  if (static_cast<int>(d.A.size()) != N || static_cast<int>(d.lb.size()) != N ||
      static_cast<int>(d.ub.size()) != N)
    return fail(error, "A, lb and ub must have the horizon's length");
  const bool c1 = d.kind == ControllerKind::Contingency;
  if (c1 && (d.coupled < 1 || d.coupled > N))
    return fail(error, "coupled n = " + std::to_string(d.coupled) + " outside 1..N");
  if (!std::isfinite(d.diff_weight) || !(d.diff_weight > 0.0))
    return fail(error, "diff_weight must be positive and finite");
  if (!std::isfinite(d.h0) || d.h0 < 0.0 || !std::isfinite(d.q0))
    return fail(error, "h0 must be finite and >= 0, q0 finite");
  for (int i = 0; i < N; ++i) {
    const double a = d.A[sz(i)], lo = d.lb[sz(i)], hi = d.ub[sz(i)];
    if (!std::isfinite(a) || !(a > 0.0))
      return fail(error, "stability weight A[" + std::to_string(i) + "] must be positive");
    if (!std::isfinite(lo) || !std::isfinite(hi) || lo > hi)
      return fail(error, "box " + std::to_string(i) + " must be finite and non-empty");
  }
  const int B = d.branches();
  for (int b = 0; b < B; ++b)
    if (!std::isfinite(d.rhs[b])) return fail(error, "rhs must be finite");
  if (d.soft && (!std::isfinite(d.rho) || !(d.rho > 0.0)))
    return fail(error, "a soft QP needs rho > 0");

  const int nz = B * N, ns = d.soft ? B : 0, nc = c1 ? d.coupled : 0;
  SparseQp s;
  s.n = nz + ns;
  s.m = d.expanded_rows();
  s.q.assign(sz(s.n), 0.0);
  s.lb.assign(sz(s.n), -std::numeric_limits<double>::infinity());
  s.ub.assign(sz(s.n), std::numeric_limits<double>::infinity());
  s.beq.assign(sz(s.m), 0.0);
  const double dw = d.diff_weight;
  for (int b = 0; b < B; ++b) {
    const int o = b * N;
    for (int i = 0; i < N; ++i) {
      // Diagonal of dw C'C is dw at the ends, 2 dw inside; h0 adds at slice 0.
      double diag = 0.0;
      if (i > 0) diag += dw;
      if (i + 1 < N) diag += dw;
      if (i == 0) diag += d.h0;
      if (diag != 0.0) s.P.push_back({o + i, o + i, diag});
      if (i + 1 < N) s.P.push_back({o + i, o + i + 1, -dw});
      s.lb[sz(o + i)] = d.lb[sz(i)];
      s.ub[sz(o + i)] = d.ub[sz(i)];
    }
    s.q[sz(o)] = d.q0;
  }
  for (int j = 0; j < ns; ++j) s.P.push_back({nz + j, nz + j, 2.0 * d.rho});
  for (int r = 0; r < nc; ++r) {
    s.Aeq.push_back({r, r, 1.0});
    s.Aeq.push_back({r, N + r, -1.0});
  }
  for (int b = 0; b < B; ++b) {
    const int row = nc + b;
    for (int i = 0; i < N; ++i) s.Aeq.push_back({row, b * N + i, d.A[sz(i)]});
    if (d.soft) s.Aeq.push_back({row, nz + b, 1.0});
    s.beq[sz(row)] = d.rhs[b];
  }
  out = std::move(s);
  return true;
}

// ---- canonical form -------------------------------------------------------------------------------
//
// Other modelling tools write the same problem with the equality rows in another order, each row
// multiplied by a nonzero factor (possibly negative), and P as the full symmetric matrix (the reader
// folds that into the upper triangle). The canonical form undoes the row part: coupling rows first,
// in slice order, as U_u[i] - U_l[i] = 0; then the stability row of U_u, then that of U_l, each with
// positive weights (and, when soft, slack coefficient exactly +1). The U_l row is rescaled onto the
// U_u row: within kRowRatioTolerance (relative) they must be the same row, and then get its exact
// values, since both branches share A. Variables keep their order. A row that is none of these is
// left for recognise() to name.

namespace {

constexpr double kRowRatioTolerance = 1e-12;

struct Row {
  std::map<int, double> entries;  // column -> nonzero value
  double rhs = 0.0;
  void scale(double f) {
    for (auto& [c, v] : entries) v = v == 0.0 ? v : v * f;
    rhs *= f;
  }
  void divide(double f) {
    for (auto& [c, v] : entries) v /= f;
    rhs /= f;
  }
};

}  // namespace

bool canonicalise(const SparseQp& in, SparseQp& out, std::string* error) {
  out = in;
  const int n = in.n, m = in.m;
  if (m < 1 || static_cast<int>(in.beq.size()) != m || static_cast<int>(in.lb.size()) != n ||
      static_cast<int>(in.ub.size()) != n)
    return true;  // not for this pass: recognise() says what is wrong
  int ns = 0;
  while (ns < n && in.lb[sz(n - 1 - ns)] == -std::numeric_limits<double>::infinity() &&
         in.ub[sz(n - 1 - ns)] == std::numeric_limits<double>::infinity())
    ++ns;
  const int B = m == 1 ? 1 : 2;
  if (m == 2 || (n - ns) % B != 0 || (ns != 0 && ns != B)) return true;
  const int N = (n - ns) / B, nz = B * N, nc = B == 2 ? m - 2 : 0;
  if (N < 1) return true;

  std::vector<Row> rows(sz(m));
  for (const Triplet& e : in.Aeq) {
    if (e.row < 0 || e.row >= m || e.col < 0 || e.col >= n) return true;
    if (e.value != 0.0) rows[sz(e.row)].entries[e.col] = e.value;
  }
  for (int r = 0; r < m; ++r) rows[sz(r)].rhs = in.beq[sz(r)];

  std::vector<Row> coupling(sz(nc));
  std::vector<bool> have_coupling(sz(nc), false);
  std::vector<Row> stability(sz(B));
  std::vector<bool> have_stability(sz(B), false);
  for (int r = 0; r < m; ++r) {
    Row row = rows[sz(r)];
    const auto& e = row.entries;
    // Coupling: v at slice i of U_u, -v at slice i of U_l, right-hand side 0.
    if (B == 2 && e.size() == 2 && row.rhs == 0.0) {
      const auto a = *e.begin(), b = *std::next(e.begin());
      const int i = a.first;
      if (i < nc && b.first == N + i && b.second == -a.second) {
        if (have_coupling[sz(i)])
          return fail(error, "equality rows couple slice " + std::to_string(i) + " twice");
        row.divide(a.second);  // v / v = 1 and -v / v = -1 exactly
        coupling[sz(i)] = row;
        have_coupling[sz(i)] = true;
        continue;
      }
    }
    // Stability: every slice of one branch with weights of one sign, and that branch's slack.
    int branch = -1;
    bool one_branch = !e.empty();
    for (const auto& [c, v] : e) {
      const int bc = c < nz ? c / N : c - nz;
      if (branch < 0) branch = bc;
      if (bc != branch) one_branch = false;
    }
    if (!one_branch || branch < 0 || branch >= B) continue;  // recognise() names it
    int slices = 0, positive = 0;
    for (const auto& [c, v] : e)
      if (c < nz) {
        ++slices;
        positive += v > 0.0 ? 1 : 0;
      }
    if (slices != N || (positive != 0 && positive != N)) continue;
    if (positive == 0) row.scale(-1.0);  // exact
    if (ns > 0) {
      const auto sl = row.entries.find(nz + branch);
      if (sl == row.entries.end() || !(sl->second > 0.0)) continue;
      row.divide(sl->second);
      row.entries[nz + branch] = 1.0;
    }
    if (have_stability[sz(branch)])
      return fail(error, "two equality rows are stability rows of branch " + std::to_string(branch));
    stability[sz(branch)] = row;
    have_stability[sz(branch)] = true;
  }
  for (int i = 0; i < nc; ++i)
    if (!have_coupling[sz(i)]) return true;
  for (int b = 0; b < B; ++b)
    if (!have_stability[sz(b)]) return true;
  if (B == 2) {
    // The U_l row onto the U_u row: one ratio for every slice, then the shared A exactly.
    Row& lo = stability[1];
    const Row& up = stability[0];
    const double ratio = lo.entries.at(N) / up.entries.at(0);
    bool same = true;
    for (int i = 0; i < N; ++i) {
      const double a = up.entries.at(i), b = lo.entries.at(N + i) / ratio;
      if (!(std::fabs(a - b) <= kRowRatioTolerance * std::fabs(a))) same = false;
    }
    // A soft row's scale is fixed by its slack's +1: there the ratio must be 1 (to rounding).
    if (same && ns > 0 && !(std::fabs(ratio - 1.0) <= kRowRatioTolerance)) same = false;
    if (same) {
      if (ns == 0) lo.rhs /= ratio;
      for (int i = 0; i < N; ++i) lo.entries[N + i] = up.entries.at(i);
    }
  }
  out.Aeq.clear();
  out.beq.assign(sz(m), 0.0);
  int r = 0;
  auto emit = [&](const Row& row) {
    for (const auto& [c, v] : row.entries) out.Aeq.push_back({r, c, v});
    out.beq[sz(r)] = row.rhs;
    ++r;
  };
  for (const Row& row : coupling) emit(row);
  for (const Row& row : stability) emit(row);
  return true;
}

// ---- recognition ----------------------------------------------------------------------------------

namespace {

// Recognition in phases. Sizes and index ranges; returns the number of trailing free variables
// (slacks) in ns.
bool check_shape(const SparseQp& qp, int& ns, std::string* error) {
  const int n = qp.n, m = qp.m;
  if (n < 1) return fail(error, "no variables");
  if (static_cast<int>(qp.q.size()) != n || static_cast<int>(qp.lb.size()) != n ||
      static_cast<int>(qp.ub.size()) != n || static_cast<int>(qp.beq.size()) != m)
    return fail(error, "q, lb, ub must have n entries and beq meq entries");
  for (const Triplet& e : qp.P)
    if (e.row < 0 || e.col < 0 || e.row >= n || e.col >= n || e.row > e.col)
      return fail(error, entry("P", e.row, e.col) + " is not in the upper triangle of an n x n matrix");
  for (const Triplet& e : qp.Aeq)
    if (e.row < 0 || e.col < 0 || e.row >= m || e.col >= n)
      return fail(error, entry("Aeq", e.row, e.col) + " is outside the meq x n matrix");

  // Slacks: the trailing variables with no bounds; every other variable has a finite box.
  ns = 0;
  while (ns < n && qp.lb[sz(n - 1 - ns)] == -std::numeric_limits<double>::infinity() &&
         qp.ub[sz(n - 1 - ns)] == std::numeric_limits<double>::infinity())
    ++ns;
  for (int i = 0; i < n - ns; ++i)
    if (!std::isfinite(qp.lb[sz(i)]) || !std::isfinite(qp.ub[sz(i)]))
      return fail(error, "variable " + std::to_string(i) + " has the bounds [" + num(qp.lb[sz(i)]) +
                             ", " + num(qp.ub[sz(i)]) +
                             "]: ZMP boxes are finite; only a soft QP's trailing slacks are free");
  return true;
}

// C1 or C2, N, n and soft, from the row count and the free variables.
bool classify(const SparseQp& qp, int ns, CondensedDescription& d, std::string* error) {
  const int n = qp.n, m = qp.m;
  int N = 0;
  if (m == 1) {
    d.kind = ControllerKind::Regular;
    d.coupled = 0;
    if (ns > 1)
      return fail(error, std::to_string(ns) + " unbounded variables: a soft C2 QP has 1 slack");
    N = n - ns;
  } else if (m >= 3) {
    d.kind = ControllerKind::Contingency;
    if (ns != 0 && ns != 2)
      return fail(error, std::to_string(ns) + " unbounded variables: a soft C1 QP has 2 slacks");
    if ((n - ns) % 2 != 0)
      return fail(error, "meq = " + std::to_string(m) + " means C1, but " + std::to_string(n - ns) +
                             " bounded variables cannot be two branches of equal length");
    N = (n - ns) / 2;
    d.coupled = m - 2;
    if (d.coupled > N)
      return fail(error, "meq = " + std::to_string(m) + " gives " + std::to_string(d.coupled) +
                             " coupling rows for a horizon of " + std::to_string(N));
  } else {
    return fail(error, "meq = " + std::to_string(m) +
                           ": a CMPC QP has 1 equality row (C2) or n_c + 2 (C1)");
  }
  if (N < 1) return fail(error, "no ZMP variables");
  d.horizon = N;
  d.soft = ns > 0;
  return true;
}

// diff_weight and h0 from P, q0 from q; both branches must cost the same.
bool recover_cost(const SparseQp& qp, const EntryMap& P, CondensedDescription& d, std::string* error) {
  const int N = d.horizon, B = d.branches();
  // Cost: diff_weight from the first off-diagonal entry, h0 from P(0,0) = diff_weight + h0.
  if (N >= 2) {
    const double off = get(P, 0, 1);
    if (!(off < 0.0) || !std::isfinite(off))
      return fail(error, "P(0,1) = " + num(off) +
                             ": the difference form needs -diff_weight < 0 there");
    d.diff_weight = -off;
    const double p00 = get(P, 0, 0);
    if (p00 < d.diff_weight)
      return fail(error, "P(0,0) = " + num(p00) + " is below diff_weight = " + num(d.diff_weight) +
                             ": h0 would be negative");
    // p00 - dw is exact when h0 <= dw; otherwise step to the h0 whose sum reproduces p00.
    double h = p00 - d.diff_weight;
    for (int step = 0; step < 4 && h + d.diff_weight != p00; ++step)
      h = std::nextafter(h, h + d.diff_weight < p00 ? std::numeric_limits<double>::infinity() : 0.0);
    d.h0 = h < 0.0 ? 0.0 : h;
  } else {
    d.diff_weight = 2.0;  // no difference term in a horizon of one: the core's value
    d.h0 = get(P, 0, 0);
  }
  d.q0 = qp.q[0];
  if (B == 2) {
    if (get(P, N, N) != get(P, 0, 0) || get(P, N, N + 1) != get(P, 0, 1) || qp.q[sz(N)] != qp.q[0])
      return fail(error, "the two branches have different costs (P or q at U_l[0] differ from U_u[0])");
  }
  return true;
}

// The coupling rows, the shared weights A and the right-hand sides.
bool recover_rows(const SparseQp& qp, const EntryMap& Aeq, CondensedDescription& d, std::string* error) {
  const int N = d.horizon, B = d.branches(), nc = d.kind == ControllerKind::Contingency ? d.coupled : 0;
  for (int r = 0; r < nc; ++r)
    if (get(Aeq, r, r) != 1.0 || get(Aeq, r, N + r) != -1.0 || qp.beq[sz(r)] != 0.0)
      return fail(error, "row " + std::to_string(r) + " is not the coupling row U_u[" +
                             std::to_string(r) + "] - U_l[" + std::to_string(r) + "] = 0");
  d.A.resize(sz(N));
  for (int i = 0; i < N; ++i) {
    const double a = get(Aeq, nc, i);
    if (!(a > 0.0))
      return fail(error, entry("Aeq", nc, i) + " = " + num(a) +
                             ": the stability row needs a positive weight on every slice");
    d.A[sz(i)] = a;
    if (B == 2 && get(Aeq, nc + 1, N + i) != a)
      return fail(error, "the stability rows differ: " + entry("Aeq", nc + 1, N + i) + " = " +
                             num(get(Aeq, nc + 1, N + i)) + " but " + entry("Aeq", nc, i) + " = " +
                             num(a) + " (both branches share A)");
  }
  for (int b = 0; b < B; ++b) d.rhs[b] = qp.beq[sz(nc + b)];
  return true;
}

// One box per slice shared by both branches, and rho of a soft QP.
bool recover_boxes(const SparseQp& qp, const EntryMap& P, CondensedDescription& d, std::string* error) {
  const int N = d.horizon, B = d.branches(), nz = B * N;
  d.lb.resize(sz(N));
  d.ub.resize(sz(N));
  for (int i = 0; i < N; ++i) {
    d.lb[sz(i)] = qp.lb[sz(i)];
    d.ub[sz(i)] = qp.ub[sz(i)];
    if (B == 2 && (qp.lb[sz(N + i)] != qp.lb[sz(i)] || qp.ub[sz(N + i)] != qp.ub[sz(i)]))
      return fail(error, "the two branches have different boxes at slice " + std::to_string(i) +
                             ": [" + num(qp.lb[sz(i)]) + ", " + num(qp.ub[sz(i)]) + "] and [" +
                             num(qp.lb[sz(N + i)]) + ", " + num(qp.ub[sz(N + i)]) + "]");
    if (qp.lb[sz(i)] > qp.ub[sz(i)])
      return fail(error, "empty box at slice " + std::to_string(i) + ": lb > ub");
  }
  if (d.soft) {
    d.rho = get(P, nz, nz) / 2.0;
    if (!(d.rho > 0.0)) return fail(error, "the slack's P entry must be positive (2 rho)");
  }

  return true;
}

// Everything else must be exactly what the expansion of the candidate writes.
bool matches_expansion(const SparseQp& qp, const EntryMap& P, const EntryMap& Aeq, const CondensedDescription& d,
                       std::string* error) {
  SparseQp e;
  if (!expand(d, e, error)) return false;
  if (!same_entries("P", P, to_map(e.P), "P must be diff_weight*C'C + h0*e0e0' per branch", error) ||
      !same_entries("Aeq", Aeq, to_map(e.Aeq), "coupling rows, then one stability row per branch",
                    error) ||
      !same_vector("q", qp.q, e.q, "only U_j[0] has a linear cost", error) ||
      !same_vector("beq", qp.beq, e.beq, "coupling rows have 0", error) ||
      !same_vector("lb", qp.lb, e.lb, "one box for both branches", error) ||
      !same_vector("ub", qp.ub, e.ub, "one box for both branches", error))
    return false;
  return true;
}

}  // namespace

bool recognise(const SparseQp& given, CondensedDescription& out, std::string* error) {
  SparseQp qp;
  if (!canonicalise(given, qp, error)) return false;
  int ns = 0;
  CondensedDescription d;
  if (!check_shape(qp, ns, error) || !classify(qp, ns, d, error)) return false;
  if (has_duplicate(qp.P)) return fail(error, "P has a duplicate entry");
  if (has_duplicate(qp.Aeq)) return fail(error, "Aeq has a duplicate entry");
  const EntryMap P = to_map(qp.P), Aeq = to_map(qp.Aeq);
  if (!recover_cost(qp, P, d, error) || !recover_rows(qp, Aeq, d, error) || !recover_boxes(qp, P, d, error) ||
      !matches_expansion(qp, P, Aeq, d, error))
    return false;
  out = std::move(d);
  return true;
}

// ---- writing --------------------------------------------------------------------------------------

void write_header(std::ostream& os) { os << "cmpc-qp " << kFormatVersion << "\n"; }

void write_footer(std::ostream& os, std::int64_t count) { os << "count " << count << "\n"; }

void write_instance(std::ostream& os, const SparseQp& qp) {
  std::string s;
  s.reserve(64 * (qp.P.size() + qp.Aeq.size() + 4 * sz(qp.n)));
  auto vec = [&s](const char* name, const std::vector<double>& v) {
    s += name;
    for (double x : v) {
      s += ' ';
      s += num(x);
    }
    s += '\n';
  };
  auto triplets = [&s](const char* name, const std::vector<Triplet>& t) {
    s += name;
    s += ' ';
    s += std::to_string(t.size());
    s += '\n';
    for (const Triplet& e : t) {
      s += std::to_string(e.row);
      s += ' ';
      s += std::to_string(e.col);
      s += ' ';
      s += num(e.value);
      s += '\n';
    }
  };
  s += "instance " + std::to_string(qp.index) + " n " + std::to_string(qp.n) + " meq " +
       std::to_string(qp.m) + " t " + num(qp.t) + "\n";
  triplets("P", qp.P);
  vec("q", qp.q);
  triplets("Aeq", qp.Aeq);
  vec("beq", qp.beq);
  vec("lb", qp.lb);
  vec("ub", qp.ub);
  if (!qp.x.empty()) vec("x", qp.x);
  if (qp.has_obj) s += "obj " + num(qp.obj) + "\n";
  s += "end\n";
  os << s;
}

std::string to_text(const std::vector<SparseQp>& instances) {
  std::ostringstream os;
  write_header(os);
  for (const SparseQp& qp : instances) write_instance(os, qp);
  write_footer(os, static_cast<std::int64_t>(instances.size()));
  return os.str();
}

QpFileWriter::QpFileWriter(std::ostream& os) : os_(&os) { write_header(os); }

void QpFileWriter::finish() { write_footer(*os_, written_); }

bool QpFileWriter::write(std::int64_t k, double t_k, const CondensedDescription& d,
                         std::string* error, const std::vector<double>* x, const double* obj) {
  SparseQp s;
  if (!expand(d, s, error)) return false;
  s.index = k;
  s.t = t_k;
  if (x) {
    if (static_cast<int>(x->size()) != s.n)
      return fail(error, "reference x has " + std::to_string(x->size()) + " values, the QP " +
                             std::to_string(s.n) + " variables");
    for (double v : *x)
      if (!std::isfinite(v)) return fail(error, "reference x is not finite");
    s.x = *x;
  }
  if (obj) {
    if (!std::isfinite(*obj)) return fail(error, "reference objective is not finite");
    s.has_obj = true;
    s.obj = *obj;
  }
  write_instance(*os_, s);
  ++written_;
  return true;
}

// ---- parsing --------------------------------------------------------------------------------------

namespace {

class LineReader {
 public:
  explicit LineReader(std::istream& is) : is_(is) {}

  // Next non-blank line split into whitespace-separated tokens; false at the end of the input or
  // at a line or file beyond the limits (then error() says which).
  bool next() {
    tokens_.clear();
    while (read_line()) {
      ++line_;
      std::string_view v(text_);
      std::size_t i = 0;
      while (i < v.size()) {
        while (i < v.size() && is_space(v[i])) ++i;
        std::size_t j = i;
        while (j < v.size() && !is_space(v[j])) ++j;
        if (j > i) tokens_.push_back(v.substr(i, j - i));
        i = j;
      }
      if (!tokens_.empty()) return true;
    }
    return false;
  }
  const std::string& limit_error() const { return limit_error_; }
  const std::vector<std::string_view>& tokens() const { return tokens_; }
  int line() const { return line_; }

 private:
  static bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }
  // getline with the caps: a file without newlines (/dev/zero) must not grow memory without bound.
  bool read_line() {
    text_.clear();
    std::streambuf* sb = is_.rdbuf();
    if (!sb || !limit_error_.empty()) return false;
    bool any = false;
    for (;;) {
      const int c = sb->sbumpc();
      if (c == std::char_traits<char>::eof()) return any;
      any = true;
      if (++bytes_ > kMaxFileBytes) {
        limit_error_ = "file longer than " + std::to_string(kMaxFileBytes) + " bytes";
        return false;
      }
      if (c == '\n') return true;
      if (text_.size() >= kMaxLineBytes) {
        ++line_;
        limit_error_ = "line longer than " + std::to_string(kMaxLineBytes) + " bytes";
        return false;
      }
      text_.push_back(static_cast<char>(c));
    }
  }
  std::istream& is_;
  unsigned long long bytes_ = 0;
  std::string limit_error_;
  std::string text_;
  std::vector<std::string_view> tokens_;
  int line_ = 0;
};

bool parse_double(std::string_view tok, double& v) {
  if (tok.size() > 1 && tok[0] == '+' && tok[1] != '-' && tok[1] != '+') tok.remove_prefix(1);
  const char* end = tok.data() + tok.size();
  const auto r = std::from_chars(tok.data(), end, v);
  return r.ec == std::errc() && r.ptr == end;
}

template <typename Int>
bool parse_int(std::string_view tok, Int& v) {
  const char* end = tok.data() + tok.size();
  const auto r = std::from_chars(tok.data(), end, v);
  return r.ec == std::errc() && r.ptr == end;
}

class Parser {
 public:
  Parser(std::istream& is, std::string* error) : in_(is), error_(error) {}

  bool run(std::vector<SparseQp>& out, ReadInfo& info) {
    if (!next()) return in_.limit_error().empty() ? err("empty input: expected the header 'cmpc-qp 2'") : false;
    const auto& h = in_.tokens();
    if (h.size() != 2 || h[0] != "cmpc-qp") return err("expected the header 'cmpc-qp 2'");
    if (h[1] == "1") {
      info.version = 1;
      info.warning = "format version 1 has no count line: a file cut between instances cannot be detected";
    } else if (h[1] == "2") {
      info.version = 2;
    } else {
      return err("unsupported format version '" + std::string(h[1]) + "' (this reader knows 1 and 2)");
    }
    while (next()) {
      if (info.version >= 2 && in_.tokens()[0] == "count") return footer(out.size());
      SparseQp qp;
      if (!instance(qp)) return false;
      out.push_back(std::move(qp));
    }
    if (!in_.limit_error().empty()) return false;
    if (info.version >= 2)
      return err("file ends after " + std::to_string(out.size()) + " instances without its 'count' line (cut short?)");
    return true;
  }

 private:
  bool err(const std::string& what) {
    if (error_) *error_ = "line " + std::to_string(in_.line()) + ": " + what;
    return false;
  }
  // LineReader::next, with a cap hit reported as the error.
  bool next() {
    if (in_.next()) return true;
    if (!in_.limit_error().empty()) err(in_.limit_error());
    return false;
  }
  // "count <K>": K must be the instances read, and nothing may follow.
  bool footer(std::size_t read) {
    const auto& t = in_.tokens();
    unsigned long long k = 0;
    if (t.size() != 2 || !parse_int(t[1], k)) return err("expected 'count <K>', found '" + found() + "'");
    if (k != read)
      return err("the count line says " + std::string(t[1]) + " instances, the file has " + std::to_string(read));
    if (next()) return err("text after the count line: '" + found() + "'");
    return in_.limit_error().empty();
  }
  std::string found() const {
    std::string s;
    for (std::size_t i = 0; i < in_.tokens().size() && i < 4; ++i) {
      if (i) s += ' ';
      s += std::string(in_.tokens()[i]);
    }
    return in_.tokens().size() > 4 ? s + " ..." : s;
  }
  bool need_line(const char* what) {
    if (next()) return true;
    if (!in_.limit_error().empty()) return false;
    return err(std::string("unexpected end of file: expected ") + what);
  }

  bool instance(SparseQp& qp) {
    const auto& t = in_.tokens();
    qp.line = in_.line();
    if (t.size() != 8 || t[0] != "instance" || t[2] != "n" || t[4] != "meq" || t[6] != "t")
      return err("expected 'instance <k> n <n> meq <m> t <t_k>', found '" + found() + "'");
    if (!parse_int(t[1], qp.index)) return err("instance number '" + std::string(t[1]) + "' is not an integer");
    if (!parse_int(t[3], qp.n) || qp.n < 1 || qp.n > kMaxVariables)
      return err("n must be an integer in 1.." + std::to_string(kMaxVariables));
    if (!parse_int(t[5], qp.m) || qp.m < 0 || qp.m > qp.n + 2)
      return err("meq must be an integer in 0..n+2");
    if (!parse_double(t[7], qp.t) || !std::isfinite(qp.t)) return err("t must be a finite number");
    if (!need_line("'P <nnz>'") || !triplets("P", qp.n, qp.n, true, qp.P)) return false;
    if (!need_line("'q'") || !vector("q", qp.n, false, false, qp.q)) return false;
    if (!need_line("'Aeq <nnz>'") || !triplets("Aeq", qp.m, qp.n, false, qp.Aeq)) return false;
    if (!need_line("'beq'") || !vector("beq", qp.m, false, false, qp.beq)) return false;
    if (!need_line("'lb'") || !vector("lb", qp.n, true, false, qp.lb)) return false;
    if (!need_line("'ub'") || !vector("ub", qp.n, false, true, qp.ub)) return false;
    if (!need_line("'x', 'obj' or 'end'")) return false;
    if (in_.tokens()[0] == "x") {
      if (!vector("x", qp.n, false, false, qp.x)) return false;
      if (!need_line("'obj' or 'end'")) return false;
    }
    if (in_.tokens()[0] == "obj") {
      if (in_.tokens().size() != 2 || !parse_double(in_.tokens()[1], qp.obj) || !std::isfinite(qp.obj))
        return err("expected 'obj <v>' with a finite number");
      qp.has_obj = true;
      if (!need_line("'end'")) return false;
    }
    if (in_.tokens().size() != 1 || in_.tokens()[0] != "end")
      return err("expected 'end' of instance " + std::to_string(qp.index) + ", found '" + found() + "'");
    return true;
  }

  bool triplets(const char* name, int rows, int cols, bool upper, std::vector<Triplet>& out) {
    const auto& t = in_.tokens();
    long long nnz = -1;
    if (t.size() != 2 || t[0] != name || !parse_int(t[1], nnz) || nnz < 0)
      return err(std::string("expected '") + name + " <nnz>', found '" + found() + "'");
    const long long cap = static_cast<long long>(rows) * cols;
    if (nnz > cap) return err(std::string(name) + " cannot have more than rows x cols entries");
    std::map<Key, int> seen;  // entry -> line, to name a duplicate's first occurrence
    for (long long e = 0; e < nnz; ++e) {
      if (!need_line("a '<i> <j> <v>' entry")) return false;
      const auto& r = in_.tokens();
      Triplet x;
      if (r.size() != 3 || !parse_int(r[0], x.row) || !parse_int(r[1], x.col) || !parse_double(r[2], x.value))
        return err(std::string("expected a ") + name + " entry '<i> <j> <v>', found '" + found() + "'");
      if (x.row < 0 || x.row >= rows || x.col < 0 || x.col >= cols)
        return err(entry(name, x.row, x.col) + " is outside the " + std::to_string(rows) + " x " +
                   std::to_string(cols) + " matrix (indices are 0-based)");

      if (!std::isfinite(x.value)) return err(entry(name, x.row, x.col) + " is not finite");
      const auto ins = seen.emplace(Key{x.row, x.col}, in_.line());
      if (!ins.second)
        return err("duplicate entry " + entry(name, x.row, x.col) + " (first on line " +
                   std::to_string(ins.first->second) + ")");
      out.push_back(x);
    }
    return !upper || fold_symmetric(name, seen, out);
  }

  // P as the upper triangle (each off-diagonal entry once), or as the full symmetric matrix (every
  // off-diagonal entry with its mirror, of the same value): folded into the upper triangle.
  bool fold_symmetric(const char* name, const std::map<Key, int>& lines, std::vector<Triplet>& t) {
    std::map<Key, double> value;
    bool any_lower = false;
    for (const Triplet& e : t) {
      value[{e.row, e.col}] = e.value;
      any_lower = any_lower || e.row > e.col;
    }
    if (!any_lower) return true;
    for (const Triplet& e : t) {
      if (e.row == e.col) continue;
      const auto mirror = value.find({e.col, e.row});
      if (mirror == value.end() || mirror->second != e.value) {
        const Key lower{std::max(e.row, e.col), std::min(e.row, e.col)};
        const Key upper{lower.second, lower.first};
        const auto line = lines.find(mirror == value.end() ? Key{e.row, e.col} : lower);
        const std::string at = line != lines.end() ? "line " + std::to_string(line->second) + ": " : "";
        std::string what;
        if (mirror != value.end())
          what = entry(name, lower.first, lower.second) + " differs from its mirror " + entry(name, upper.first, upper.second);
        else if (e.row > e.col)
          what = entry(name, e.row, e.col) + " is below the diagonal without its mirror " + entry(name, e.col, e.row);
        else
          what = entry(name, e.row, e.col) + " has no mirror " + entry(name, e.col, e.row) + " while other entries are below the diagonal";
        if (error_) *error_ = at + what + ": give the upper triangle or the full symmetric matrix";
        return false;
      }
    }
    std::vector<Triplet> upper_only;
    for (const Triplet& e : t)
      if (e.row <= e.col) upper_only.push_back(e);
    t = std::move(upper_only);
    return true;
  }

  // allow_minus_inf: lb; allow_plus_inf: ub. NaN is never a value.
  bool vector(const char* name, int count, bool allow_minus_inf, bool allow_plus_inf,
              std::vector<double>& out) {
    const auto& t = in_.tokens();
    if (t[0] != name) return err(std::string("expected '") + name + "', found '" + found() + "'");
    if (static_cast<int>(t.size()) - 1 != count)
      return err(std::string("'") + name + "' needs " + std::to_string(count) + " values, found " +
                 std::to_string(t.size() - 1));
    out.resize(sz(count));
    for (int i = 0; i < count; ++i) {
      double v = 0.0;
      if (!parse_double(t[sz(i + 1)], v))
        return err(std::string(name) + " value " + std::to_string(i) + " '" + std::string(t[sz(i + 1)]) +
                   "' is not a number");
      const bool ok = std::isfinite(v) || (allow_minus_inf && v < 0.0 && std::isinf(v)) ||
                      (allow_plus_inf && v > 0.0 && std::isinf(v));
      if (!ok) return err(std::string(name) + " value " + std::to_string(i) + " is not allowed to be " + num(v));
      out[sz(i)] = v;
    }
    return true;
  }

  LineReader in_;
  std::string* error_;
};

}  // namespace

bool read_qp_text(std::istream& is, std::vector<SparseQp>& out, std::string* error, ReadInfo* info) {
  Parser p(is, error);
  ReadInfo local;
  return p.run(out, info ? *info : local);
}

bool read_qp_file(const std::string& path, std::vector<SparseQp>& out, std::string* error, ReadInfo* info) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) return fail(error, "cannot read '" + path + "': it is a directory");
  std::ifstream f(path, std::ios::binary);
  if (!f) return fail(error, "cannot open '" + path + "'");
  std::string e;
  if (!read_qp_text(f, out, &e, info)) return fail(error, path + ":" + e.substr(5));  // "path:<L>: ..."
  return true;
}

}  // namespace cmpc::qpio
