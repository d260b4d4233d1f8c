// Dual active-set solver (Goldfarb–Idnani family) for the tick QP of condensed_qp.hpp.
//
// What it exploits:
//  * Bounds only fix variables, so a working set is a set of fixed variables and each iteration
//    solves the equality-constrained QP on the free ones.
//  * The contingency coupling U_u[i] = U_l[i] (i < n) is substituted: the n shared values plus the
//    two tails form a tree (a path for C2, a "Y" for C1) whose Hessian is a weighted graph
//    Laplacian. Eliminating leaves first factors it with no fill: an LDL' of O(V) (V = 2N - n for
//    C1, N for C2).
//  * The remaining equality rows (one stability row per branch, at most 2) go through a Schur
//    complement of size <= 2.
//  * The semi-definite case (w_prev = 0, nothing fixed: constant shifts cost nothing) is handled
//    exactly, without regularisation: the root is grounded and the null direction 1 becomes one more
//    unknown, fixed by the stability rows (sum of stationarity rows: (E 1)' lambda = 1' r).
//
// Complexity: a status change refactors only the changed variable's path to its first fixed
// ancestor (the divisions, which form a serial chain); each iteration then does one backward
// sweep for the two rows and the step direction plus a few elementwise passes: O(V) time per
// iteration, O(V) memory (thirteen vectors of 2 NMax; workspace_bytes()), no dense matrix anywhere.
// Iterations are bounded by settings().max_iterations. The start (cold or warm from the previous
// active set, shifted one slice) goes through at most kActiveSetRounds primal-dual active-set rounds,
// which usually land on the optimum; their result is then made dual feasible for the
// Goldfarb–Idnani loop, which carries the guarantee. A round's equality solve is kept parametric in
// the rows' multipliers (x_ = H^{-1} r, y = H^{-1} E' and their sums with E): the first round sweeps
// the whole tree once (factor_forward, then back_substitute), each later one recomputes only the
// components its status changes touch (update_components; beyond the change log, with the root
// fixed, the chains that had changes: update_chains) and then one pass gives z, the multipliers and
// the next decisions (round_pass), and, in the round that changes nothing, the KKT residuals of the
// result. A pass leaves out a tail that nothing touched since the last one, whose row multiplier is
// unchanged: in a soft fallback one branch's box often holds its whole tail fixed, round after round.
//
// Linear independence of the working set (hard rows) is decided combinatorially: every A_i > 0, so
// the rows restricted to the free set have full rank iff each row has a free variable and, for C1,
// the two rows are not equal there (some tail variable free). Adding a bound that breaks this is a
// dual-only step; if nothing can be dropped, the QP is infeasible (exact, as in Goldfarb–Idnani).
//
// No allocation, no exceptions; the same inputs give bit-identical outputs.
#pragma once
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

#include <Eigen/Core>

#include "cmpc/condensed_qp.hpp"
#include "cmpc/solver_types.hpp"

namespace cmpc {

// Primal-dual point in the layout of the expanded QP (z = [U_u; U_l] for C1, z = U for C2):
//   P z + q + Aeq' lambda - mu = 0, with Aeq rows: C1 = n coupling rows (U_u[i] - U_l[i] = 0),
//   then the stability rows of branch u and l; C2 = the one stability row.
//   mu_i > 0: lower bound of z_i active; mu_i < 0: upper bound active; 0: free.
//   slack[j]: the soft fallback's s_j (0 when hard), A' U_j + s_j = rhs[j].
template <typename T, int NMax>
struct PrimalDual {
  Eigen::Matrix<T, 2 * NMax, 1> z;
  Eigen::Matrix<T, 2 * NMax, 1> mu;
  Eigen::Matrix<T, NMax + 2, 1> lambda;
  T slack[2];
};

template <typename T, int NMax>
class DualActiveSetSolver {
  static constexpr int kMaxVars = 2 * NMax;
  static_assert(kMaxVars <= 32767, "indices are stored in 16 bits");

 public:
  DualActiveSetSolver() = default;

  // The default cap on active-set changes (settings().max_iterations = 0) for a QP of this shape:
  // 4 V + 8, V = the merged variables (2N - n for C1, N for C2; 199 for the paper's C1 at N = 100,
  // so 804). A solve costs at most that many iterations of O(V) each (plus at most
  // kActiveSetRounds + 1 equality solves of O(V) in its start), so a firmware budget can be
  // computed from N alone.
  static constexpr int default_iteration_cap(ControllerKind kind, int horizon, int coupled) {
    const int vars = kind == ControllerKind::Contingency ? 2 * horizon - coupled : horizon;
    return 4 * vars + 8;
  }

  SolverSettings<T>& settings() { return settings_; }
  const SolverSettings<T>& settings() const { return settings_; }

  // Solves `qp` (any runtime horizon <= NMax). Never allocates, never throws. primal_dual() reads
  // `qp` again, so keep it alive and unchanged while you query this solve's point.
  [[nodiscard]] SolveResult<T> solve(const CondensedQp<T, NMax>& qp, WarmStart warm) {
    SolveResult<T> res;
    solved_ = false;
    exact_ = false;
    qp_ = &qp;
    if (qp.validate() != Status::Ok || settings_.max_iterations < 0) {
      has_active_set_ = false;
      res.status = SolveStatus::InvalidProblem;
      return res;
    }
    const bool reuse = warm != WarmStart::Cold && has_active_set_ && prev_kind_ == qp.kind &&
                       prev_horizon_ == qp.horizon && prev_coupled_ == coupled_of(qp);
    setup(qp);
    prev_kind_ = qp.kind;
    prev_horizon_ = qp.horizon;
    prev_coupled_ = coupled_of(qp);
    has_active_set_ = false;
    // n = N for C1: both rows live on the same variables. Hard: feasible only if they agree.
    if (collapsed_ && !soft_ && qp.rhs[0] != qp.rhs[1]) {
      res.status = SolveStatus::Infeasible;
      return res;
    }
    if (reuse && warm == WarmStart::Shifted) shift_active_set();
    if (!reuse)
      for (int i = 0; i < nv_; ++i) status_[i] = kFree;
    cold_start_ = !reuse;
    count_free();
    changes_ = 0;
    cache_valid_ = false;
    start_kkt_valid_ = false;
    stale_ = kAllChains;
    max_iterations_ = settings_.max_iterations > 0
                          ? settings_.max_iterations
                          : default_iteration_cap(qp.kind, qp.horizon, coupled_of(qp));

    int iterations = 0;
    bool clean = false;  // the start ended primal and dual feasible: nothing for the loop to add
    SolveStatus st = start_dual_feasible(iterations, clean);
    if (st == SolveStatus::Optimal && !clean) st = iterate(iterations);
    res.status = st;
    res.iterations = iterations;
    if (st == SolveStatus::Optimal || st == SolveStatus::IterationLimit) {
      solved_ = true;
      if (clean && start_kkt_valid_) {  // the start's last pass measured this very point
        res.kkt = start_kkt_;
        res.objective = start_objective_;
      } else {
        compute_kkt(res, exact_);
      }
      // The steps accumulate rounding; when the residuals show it, re-solve the final working set
      // exactly and measure again. A point that already is the working set's equality solve (no
      // step since, no status change since: exact_ and changes_ == 0) would be recomputed bit for
      // bit, so it is kept. (A start phase cut short by the cap may leave status changes the
      // factor has not seen yet.)
      T threshold = polish_threshold();
      if (res.kkt.max() > threshold && !(exact_ && changes_ == 0) &&
          (changes_ == 0 || sync_factor(false)) && solve_working_set(false)) {
        compute_kkt(res, true);
        threshold = polish_threshold();
      }
      if (st == SolveStatus::Optimal && !(res.kkt.max() <= T(1e3) * threshold))
        res.status = SolveStatus::NumericalFailure;  // never call optimal what KKT does not back
      has_active_set_ = res.status == SolveStatus::Optimal;
    }
    return res;
  }

  // After an Optimal solve: U_j[i] (branch 0 = u, 1 = l; C2 has branch 0 only), and U[0].
  T plan(int branch, int i) const { return z_[merged_index(branch, i)]; }
  T zmp_command() const { return plan(0, 0); }

  // The whole primal-dual point of the last solve, in the expanded layout above.
  void primal_dual(PrimalDual<T, NMax>& out) const {
    out.z.setZero();
    out.mu.setZero();
    out.lambda.setZero();
    out.slack[0] = out.slack[1] = T(0);
    if (qp_ == nullptr || !solved_) return;
    const int N = qp_->horizon;
    const int branches = qp_->branches();
    const int n = coupled_of(*qp_);
    for (int b = 0; b < branches; ++b) {
      for (int s = 0; s < N; ++s) {
        out.z(b * N + s) = expanded_z(b, s);
        out.mu(b * N + s) = expanded_mu(b, s);
      }
      out.slack[b] = slack(b);
      out.lambda(n + b) = stability_multiplier(b);
    }
    for (int s = 0; s < n; ++s) out.lambda(s) = coupling_multiplier(s);
  }

  static constexpr std::size_t workspace_bytes() { return sizeof(DualActiveSetSolver); }

 private:
  using Index16 = std::int16_t;
  static constexpr std::int8_t kFree = 0, kLower = 1, kUpper = -1;
  static constexpr int kActiveSetRounds = 12;
  static constexpr int kChangeLog = 64;   // changes a local update can follow (update_components)
  static constexpr int kWideChanges = 16;  // see update_cached_solve
  static constexpr int kPathRefreshes = 8;  // changes sync_factor folds in path by path
  // KKT residual above which the final point is recomputed from the working set: a few ulps of
  // the largest term in the stationarity rows (weights, multipliers).
  T polish_threshold() const {
    T scale = T(1) + qp_->diff_weight + qp_->h0 + std::fabs(g0_) + std::fabs(lambda_[0]) +
              std::fabs(lambda_[1]);
    for (int i = 0; i < nv_; ++i)
      if (mu_[i] > scale) scale = mu_[i];
    return T(64) * std::numeric_limits<T>::epsilon() * scale;
  }
  static int coupled_of(const CondensedQp<T, NMax>& qp) {
    return qp.kind == ControllerKind::Contingency ? qp.coupled : 0;
  }

  // ---- problem layout -------------------------------------------------------------------------
  // Merged variables in elimination order (children before parents), so every sweep runs over
  // consecutive memory: [tail 0 from U_u[N-1] down to U_u[n] | tail 1 likewise | shared s_0 ..
  // s_{n-1}]. The root is the last shared value; each tail's last entry hangs from it. C2 and C1
  // with n = N have no tails. Blocks: 0 = tail 0 (row 0), 1 = tail 1 (row 1), 2 = shared (all rows).
  void setup(const CondensedQp<T, NMax>& qp) {
    const int N = qp.horizon;
    soft_ = qp.soft;
    const bool c1 = qp.kind == ControllerKind::Contingency;
    branches_ = c1 ? 2 : 1;
    collapsed_ = c1 && qp.coupled == N;
    nsh_ = c1 ? qp.coupled : N;
    ntail_ = c1 ? N - qp.coupled : 0;
    rows_ = (c1 && !collapsed_) ? 2 : 1;
    sh0_ = rows_ * ntail_;
    nv_ = sh0_ + nsh_;
    root_ = nv_ - 1;
    if (collapsed_) {  // two soft rows of weight rho on the same values: one of weight 2 rho
      rhs_[0] = (qp.rhs[0] + qp.rhs[1]) / T(2);
      half_inv_rho_ = soft_ ? T(1) / (T(4) * qp.rho) : T(0);
    } else {
      rhs_[0] = qp.rhs[0];
      rhs_[1] = qp.rhs[1];
      half_inv_rho_ = soft_ ? T(1) / (T(2) * qp.rho) : T(0);
    }
    // The tree (parents, weights, diagonal) depends only on the shape and the Hessian's weights,
    // which stay the same from tick to tick; the rows and bounds are read every solve.
    const bool same_shape = tree_kind_ == qp.kind && tree_horizon_ == N && tree_coupled_ == coupled_of(qp);
    const bool same_tree = same_shape && tree_diff_weight_ == qp.diff_weight && tree_h0_ == qp.h0;
    // The rows depend on the shape and A only, and A stays the same from tick to tick: compare
    // (row 0 holds every A_i once; row 1 was written from the same A alongside it) instead of
    // rewriting both rows.
    bool same_rows = same_shape;
    for (int k = 0; k < ntail_ && same_rows; ++k) same_rows = e0_[k] == qp.A(N - 1 - k);
    for (int j = 0; j < nsh_ && same_rows; ++j) same_rows = e0_[sh0_ + j] == qp.A(j);
    tree_kind_ = qp.kind;
    tree_horizon_ = N;
    tree_coupled_ = coupled_of(qp);
    tree_diff_weight_ = qp.diff_weight;
    tree_h0_ = qp.h0;
    if (!same_rows) {
      for (int k = 0; k < ntail_; ++k)
        for (int b = 0; b < rows_; ++b) place(b * ntail_ + k, N - 1 - k, qp);
      for (int j = 0; j < nsh_; ++j) place(sh0_ + j, j, qp);
    }
    if (!same_tree) build_tree(qp);
    g0_ = T(branches_) * qp.q0;
    semidefinite_ = !(qp.h0 > T(0));
    null_row_[0] = null_row_[1] = T(0);
    for (int i = 0; i < nv_; ++i) {
      null_row_[0] += e0_[i];
      null_row_[1] += e1_[i];
    }
  }
  void build_tree(const CondensedQp<T, NMax>& qp) {
    const T w_tail = qp.diff_weight;
    const T w_shared = T(branches_) * qp.diff_weight;  // shared differences count in every branch
    for (int k = 0; k < ntail_; ++k)
      for (int b = 0; b < rows_; ++b) {
        const int i = b * ntail_ + k;
        parent_[i] = static_cast<Index16>(k + 1 < ntail_ ? i + 1 : root_);
        edge_w_[i] = w_tail;
      }
    for (int j = 0; j < nsh_; ++j) {
      const int i = sh0_ + j;
      parent_[i] = static_cast<Index16>(j + 1 < nsh_ ? i + 1 : -1);
      edge_w_[i] = j + 1 < nsh_ ? w_shared : T(0);
    }
    for (int i = 0; i < nv_; ++i) hd_[i] = T(0);
    for (int i = 0; i < nv_; ++i) {
      const int p = parent_[i];
      if (p < 0) continue;
      hd_[i] += edge_w_[i];
      hd_[p] += edge_w_[i];
    }
    hd_[sh0_] += T(branches_) * qp.h0;  // U_j[0] = s_0 in every branch
  }
  void place(int i, int slice, const CondensedQp<T, NMax>& qp) {
    slice_[i] = static_cast<Index16>(slice);
    const int b = block(i);
    e0_[i] = b != 1 ? qp.A(slice) : T(0);
    e1_[i] = rows_ == 2 && b != 0 ? qp.A(slice) : T(0);
  }
  T lb(int i) const { return qp_->lb(slice_[i]); }
  T ub(int i) const { return qp_->ub(slice_[i]); }
  // The bound a fixed variable sits on.
  T bound(int i) const { return status_[i] == kLower ? lb(i) : ub(i); }
  // A fixed variable onto its bound, its terms out of e = rhs - E_W z_W; returns the bound.
  T fix_on_bound(int i, T& e0, T& e1) {
    const T zi = bound(i);
    z_[i] = zi;
    e0 -= e0_[i] * zi;
    e1 -= e1_[i] * zi;
    return zi;
  }
  // E' l at variable i.
  T rows_times(int i, const T l[2]) const { return e0_[i] * l[0] + e1_[i] * l[1]; }

  int block(int i) const { return i >= sh0_ ? 2 : (i >= ntail_ ? 1 : 0); }
  T g(int i) const { return i == sh0_ ? g0_ : T(0); }

  int merged_index(int branch, int s) const {
    if (s < nsh_) return sh0_ + s;
    const int b = rows_ == 2 ? branch : 0;
    return b * ntail_ + (qp_->horizon - 1 - s);
  }

  // ---- working set bookkeeping ----------------------------------------------------------------
  // Slice s takes the status slice s + 1 had, except each branch's last slice, which keeps its
  // own: the end of the horizon has a boundary layer of its own that stays with the end while the
  // footholds' pattern moves with time. Freeing it instead made most ticks fix it again: on the
  // paper's sine run (C1, both axes) that cost 548 start rounds over 260 ticks, against 447.
  void shift_active_set() {
    // In place (no copy on the stack): the statuses the last shared slice inherits are read first;
    // a tail moves up, so it is walked downwards, the shared slices the other way.
    std::int8_t next = status_[sh0_ + nsh_ - 1];
    if (ntail_ > 0) {
      next = status_[ntail_ - 1];
      for (int b = 1; b < rows_; ++b)
        if (status_[b * ntail_ + ntail_ - 1] != next) next = kFree;
    }
    // A tail is stored from its last slice down (merged index b ntail + N - 1 - s), so slice s
    // taking slice s + 1's status moves each tail's statuses one place up; shared slices (stored
    // in slice order) move one place down.
    for (int b = 0; b < rows_; ++b) {
      const int t0 = b * ntail_;
      for (int k = ntail_ - 1; k > 0; --k) status_[t0 + k] = status_[t0 + k - 1];
    }
    for (int j = 0; j + 1 < nsh_; ++j) status_[sh0_ + j] = status_[sh0_ + j + 1];
    // The last shared slice inherits slice nsh's status, from every tail only where they agree
    // (C2 and n = N: it is the last slice, and keeps its own).
    status_[sh0_ + nsh_ - 1] = next;
  }

  void count_free() {
    free_[0] = free_[1] = free_[2] = 0;
    for (int i = 0; i < nv_; ++i) {
      act_[i] = status_[i] == kFree ? 1 : 0;
      free_[block(i)] += act_[i];
    }
  }
  void set_status(int i, std::int8_t st) {
    if ((status_[i] == kFree) != (st == kFree)) free_[block(i)] += st == kFree ? 1 : -1;
    status_[i] = st;
    act_[i] = st == kFree ? 1 : 0;
  }
  // Do the hard rows restricted to the free set (counts per block) have full row rank?
  bool rows_independent(const int c[3]) const {
    if (soft_) return true;
    if (rows_ == 1) return c[0] + c[1] + c[2] > 0;
    return (c[2] + c[0] > 0) && (c[2] + c[1] > 0) && (c[0] + c[1] > 0);
  }

  // Frees fixed variables until the hard rows have full rank on the free set (a guessed working
  // set can fix a whole tail); false if that is impossible.
  bool repair_rank() {
    while (!rows_independent(free_)) {
      int begin = 0, end = nv_;
      if (rows_ == 2) {  // free a variable of the tail whose row lacks freedom
        begin = (free_[2] + free_[1] == 0) ? ntail_ : 0;
        end = begin + ntail_;
      }
      int i = end - 1;
      while (i >= begin && status_[i] == kFree) --i;
      if (i < begin) return false;
      log_status(i, kFree);
    }
    return true;
  }

  // Status changes between two solves of the start phase: a few are cheaper to fold into the
  // factor one path at a time (refresh) than to refactor; many are not.
  void log_status(int i, std::int8_t st, bool write_z = true) {
    set_status(i, st);
    if (write_z && st != kFree) z_[i] = bound(i);  // as the cache expects
    if (changes_ < kChangeLog) changed_[changes_] = static_cast<Index16>(i);
    ++changes_;
    changed_chains_ |= chains_of(i, i);
  }
  bool sync_factor(bool full) {
    const int count = changes_;
    changes_ = 0;
    // Path by path, each node is recomputed from children that are either updated or not yet. Below
    // the root every node has its parent's edge on its diagonal, so any such mix keeps its pivot
    // positive; the root alone can meet a mix of subtrees that all show "nothing fixed" (singular)
    // half way, so it is recomputed once more at the end, when all its subtrees are final.
    const bool grounding_changes =
        (semidefinite_ && free_[0] + free_[1] + free_[2] == nv_) != grounded_;
    // Each path runs up to its component's top: beyond a few changes one sweep is cheaper.
    if (full || count > kPathRefreshes || grounding_changes) return full_factor();
    // Descendants before ancestors (smaller index first), so every path sees final values below.
    for (int a = 1; a < count; ++a)
      for (int b = a; b > 0 && changed_[b - 1] > changed_[b]; --b) {
        const Index16 t = changed_[b];
        changed_[b] = changed_[b - 1];
        changed_[b - 1] = t;
      }
    lenient_root_ = true;
    bool ok = true;
    for (int c = 0; c < count && ok; ++c) ok = refresh(changed_[c]);
    lenient_root_ = false;
    return ok && recompute_node(root_);
  }

  // ---- the start phase's equality solves, parametric in the rows' multipliers ------------------
  // Between rounds the working set changes in a few places, and a status change at p alters the
  // factor and the solves H^{-1} r (x_), H^{-1} E' (y0_, y1_) only on the components (maximal
  // connected free sets) that p touches: the rest of the tree is cut off by fixed variables. So a
  // round keeps them (cache_valid_), with the sums S = E Y (tot_[0..2]) and E x_ (tot_[3..4]), and
  // recomputes only those components; z and the multipliers then follow from lambda.
  // In the cache x_ holds the bound on a fixed variable (y0_, y1_ are 0 there): then
  // z = x_ - Y lambda everywhere, and S lambda = E x_ - rhs needs no sum over the fixed set.
  bool update_cached_solve(bool first) {
    const bool grounding_changes =
        (semidefinite_ && free_[0] + free_[1] + free_[2] == nv_) != grounded_;
    const unsigned chains = changed_chains_;
    changed_chains_ = 0;
    bool refactor = first || grounding_changes || !cache_valid_;
    if (!refactor) {
      const int count = changes_;
      changes_ = 0;
      // In a cold start's first rounds many changes while most variables are free touch more
      // than half the tree: not worth finding out component by component. (Warm starts meet that
      // mix too, in stretches a local update does pay for.)
      const bool wide =
          cold_start_ && count > kWideChanges && 2 * (free_[0] + free_[1] + free_[2]) > nv_;
      if (!wide && (count <= kChangeLog ? update_components(count) : update_chains(chains)))
        return true;
      changes_ = count;  // too wide to be worth it: the full path below
      refactor = count > kPathRefreshes;  // as sync_factor would decide
    }
    cache_valid_ = false;
    stale_ = kAllChains;
    T e[2];
    if (refactor) {  // the factor, the right-hand sides and L^{-1} r in one sweep
      changes_ = 0;
      if (!factor_forward(e)) return false;
      if (grounded_) return true;  // solve_working_set handles the null shift
      back_substitute(-1, T(0), true);
    } else {
      if (!sync_factor(false)) return false;
      if (grounded_) return true;
      working_set_rhs(e);
      back_substitute(-1, T(0));
    }
    for (int i = 0; i < nv_; ++i)
      if (status_[i] != kFree) x_[i] = z_[i];
    tot_[0] = schur_[0][0] - half_inv_rho_;
    tot_[1] = schur_[0][1];
    tot_[2] = schur_[1][1] - half_inv_rho_;
    tot_[3] = ex_[0] + (rhs_[0] - e[0]);  // E x_ with the bounds: E_F x_F + E_W z_W
    tot_[4] = ex_[1] + (rhs_[1] - e[1]);
    sums_updated_ = false;
    cache_valid_ = true;
    return true;
  }

  // The cache's sums from its values, as a sweep sums them (x_ holds the bounds on fixed variables,
  // where y0_, y1_ are 0).
  void resum_cache() {
    T s[5] = {T(0), T(0), T(0), T(0), T(0)};
    for (int i = 0; i < nv_; ++i) {
      s[0] += e0_[i] * y0_[i];
      s[1] += e0_[i] * y1_[i];
      s[2] += e1_[i] * y1_[i];
      s[3] += e0_[i] * x_[i];
      s[4] += e1_[i] * x_[i];
    }
    for (int q = 0; q < 5; ++q) tot_[q] = s[q];
    sums_updated_ = false;
  }

  struct Span {
    Index16 lo, hi;
  };
  static constexpr int kMaxSpans = 16;  // on the stack: 4 B each
  // The lowest node of the chain that hangs from t through next-index parents, all free.
  int chain_bottom(int t) const {
    int k = t;
    while (k > 0 && parent_[k - 1] == k && act_[k - 1]) --k;
    return k;
  }
  // Inserts [lo, hi] into the sorted list of disjoint spans, merged with every span it overlaps
  // or touches, so the list holds as many spans as there are separate stretches; false when full.
  // `nodes` keeps the nodes the list covers.
  static bool add_span(Span* sp, int& n, int& nodes, int lo, int hi) {
    int a = 0;
    while (a < n && sp[a].hi + 1 < lo) ++a;  // spans wholly below
    int b = a;
    while (b < n && sp[b].lo <= hi + 1) {     // spans it overlaps or touches
      if (sp[b].lo < lo) lo = sp[b].lo;
      if (sp[b].hi > hi) hi = sp[b].hi;
      nodes -= sp[b].hi - sp[b].lo + 1;
      ++b;
    }
    nodes += hi - lo + 1;
    if (a == b) {
      if (n >= kMaxSpans) return false;
      for (int c = n; c > a; --c) sp[c] = sp[c - 1];
      ++n;
    } else if (b > a + 1) {
      for (int c = b; c < n; ++c) sp[a + 1 + c - b] = sp[c];
      n -= b - a - 1;
    }
    sp[a] = Span{static_cast<Index16>(lo), static_cast<Index16>(hi)};
    return true;
  }
  // Adds the component whose top (the free node nearest the root) is t; false when full.
  bool add_component(int t, Span* sp, int& n, int& nodes) const {
    if (!add_span(sp, n, nodes, chain_bottom(t), t)) return false;
    if (t != root_ || ntail_ == 0) return true;
    for (int b = 0; b < rows_; ++b) {  // the tails' last entries that hang from the root
      const int end = b * ntail_ + ntail_ - 1;
      if (end == root_ - 1 || !act_[end]) continue;
      if (!add_span(sp, n, nodes, chain_bottom(end), end)) return false;
    }
    return true;
  }
  // The chains (bit 0, 1: the tails; 2: the shared values) that nodes lo..hi lie on; the root's
  // status reaches every chain.
  unsigned chains_of(int lo, int hi) const {
    if (hi >= root_) return kAllChains;
    unsigned bits = 0;
    if (lo < ntail_) bits |= 1u;
    if (lo < sh0_ && hi >= ntail_) bits |= 2u;
    if (hi >= sh0_) bits |= 4u;
    return bits;
  }
  // Free k inside a span: its component is in the list already (every span is made of whole
  // components and of changed nodes, whose free neighbours' components were added with them).
  static bool covered(const Span* sp, int n, int k) {
    for (int a = 0; a < n; ++a)
      if (sp[a].lo <= k && k <= sp[a].hi) return true;
    return false;
  }
  int top_of(int k) const {
    while (parent_[k] >= 0 && act_[parent_[k]]) k = parent_[k];
    return k;
  }
  // Recomputes the factor and the cached solves on the components the logged changes touch;
  // false (nothing changed) when they cover so much of the tree that the full sweeps are cheaper.
  bool update_components(int count) {
    Span sp[kMaxSpans];
    int n = 0, nodes = 0;
    for (int c = 0; c < count && 2 * nodes <= nv_; ++c) {
      const int p = changed_[c];
      if (act_[p]) {
        if (!covered(sp, n, p) && !add_component(top_of(p), sp, n, nodes)) return false;
        continue;
      }
      if (!add_span(sp, n, nodes, p, p)) return false;
      const int par = parent_[p];
      if (par >= 0 && act_[par] && !covered(sp, n, par) && !add_component(top_of(par), sp, n, nodes))
        return false;
      bool ok = true;
      for_each_child(p, [&](int ch) {
        if (ok && act_[ch] && !covered(sp, n, ch)) ok = add_component(ch, sp, n, nodes);
      });
      if (!ok) return false;
    }
    if (2 * nodes > nv_) return false;
    return update_spans(sp, n);
  }
  // More changes than the log holds: with the root fixed the chains are apart, and a chain
  // without a change keeps its values; the chains with changes are recomputed whole.
  bool update_chains(unsigned chains) {
    if (status_[root_] == kFree) return false;
    Span sp[3];
    int n = 0, nodes = 0;
    for (int c = ntail_ > 0 ? 0 : 2; c < 3; ++c) {
      if (!(chains & (1u << c)) || (c < 2 && c >= rows_)) continue;
      const int lo = c < 2 ? c * ntail_ : sh0_, hi = c < 2 ? (c + 1) * ntail_ - 1 : root_;
      sp[n++] = Span{static_cast<Index16>(lo), static_cast<Index16>(hi)};
      nodes += hi - lo + 1;
    }
    if (2 * nodes > nv_) return false;
    // Beyond the log round_pass could not give every newly fixed variable its bound.
    for (int a = 0; a < n; ++a)
      for (int i = sp[a].lo; i <= sp[a].hi; ++i)
        if (status_[i] != kFree) z_[i] = bound(i);
    return update_spans(sp, n);
  }
  // The factor and the cached solves on the spans (sorted, disjoint, each made of whole
  // components: children before parents in the forward sweep, each node once).
  bool update_spans(const Span* sp, int m) {
    // The old terms of the sums leave, the new ones join (the sums of S are of non-negative terms).
    T d[5] = {T(0), T(0), T(0), T(0), T(0)};
    for (int a = 0; a < m; ++a)
      for (int i = sp[a].lo; i <= sp[a].hi; ++i) {
        d[0] -= e0_[i] * y0_[i];
        d[1] -= e0_[i] * y1_[i];
        d[2] -= e1_[i] * y1_[i];
        d[3] -= e0_[i] * x_[i];
        d[4] -= e1_[i] * x_[i];
      }
    // Forward: pivots, the factor towards the parent, L^{-1} E' and L^{-1} r (into x_).
    for (int a = 0; a < m; ++a)
      for (int i = sp[a].lo; i <= sp[a].hi; ++i) {
        const int par = parent_[i];
        if (par == i + 1 && i > 0 && parent_[i - 1] == i && i != sh0_) {
          // Inside a chain: the one child is i - 1 (recompute_node and the general case below,
          // term for term).
          if (!act_[i]) {
            inv_piv_[i] = ratio_[i] = fy0_[i] = fy1_[i] = T(0);
            continue;
          }
          const int ch = i - 1;
          const T rc = ratio_[ch];
          const T piv = hd_[i] - edge_w_[ch] * rc;
          if (!(piv > T(0))) return false;
          const T inv = T(1) / piv;
          inv_piv_[i] = inv;
          ratio_[i] = act_[par] ? edge_w_[i] * inv : T(0);
          fy0_[i] = e0_[i] + rc * fy0_[ch];
          fy1_[i] = e1_[i] + rc * fy1_[ch];
          T r = T(0);
          if (status_[par] != kFree) r += edge_w_[i] * z_[par];
          if (status_[ch] != kFree) r += edge_w_[ch] * z_[ch];
          x_[i] = r + rc * x_[ch];
          continue;
        }
        if (!recompute_node(i)) return false;  // a nonpositive pivot: only a full sweep decides
        if (!act_[i]) continue;  // its x_ gets the bound in the backward sweep
        T r = i == sh0_ ? -g0_ : T(0), f = T(0);
        if (par >= 0 && status_[par] != kFree) r += edge_w_[i] * z_[par];
        for_each_child(i, [&](int ch) {
          if (status_[ch] != kFree) r += edge_w_[ch] * z_[ch];
          f += ratio_[ch] * x_[ch];
        });
        x_[i] = r + f;
      }
    // Backward: y = H^{-1} E', x = H^{-1} r; a parent outside the spans is fixed (ratio 0).
    for (int a = m - 1; a >= 0; --a)
      for (int i = sp[a].hi; i >= sp[a].lo; --i) {
        const int par = parent_[i];
        const T inv = inv_piv_[i], rt = ratio_[i];
        const T v0 = fy0_[i] * inv + (par >= 0 ? rt * y0_[par] : T(0));
        const T v1 = fy1_[i] * inv + (par >= 0 ? rt * y1_[par] : T(0));
        const T v2 = act_[i] ? x_[i] * inv + (par >= 0 ? rt * x_[par] : T(0)) : z_[i];
        y0_[i] = v0;
        y1_[i] = v1;
        x_[i] = v2;
        d[0] += e0_[i] * v0;
        d[1] += e0_[i] * v1;
        d[2] += e1_[i] * v1;
        d[3] += e0_[i] * v2;
        d[4] += e1_[i] * v2;
      }
    for (int q = 0; q < 5; ++q) tot_[q] += d[q];
    if (m > 0) sums_updated_ = true;
    for (int a = 0; a < m; ++a) stale_ |= chains_of(sp[a].lo, sp[a].hi);
    return true;
  }

  // H z + g + E' lambda at node i.
  T gradient(int i, T l0, T l1) const {
    T gr = hd_[i] * z_[i] + (e0_[i] * l0 + e1_[i] * l1);
    const int par = parent_[i];
    if (par >= 0) gr -= edge_w_[i] * z_[par];
    for_each_child(i, [&](int c) { gr -= edge_w_[c] * z_[c]; });
    return i == sh0_ ? gr + g0_ : gr;
  }

  // The rounds erode a run of fixed variables by one variable per round at each end: an inner
  // multiplier of the run turns negative only once its neighbour is free. Where a variable e this
  // round frees is its component's new top (its parent stays fixed), e's value with lambda frozen
  // costs O(1): the children's factor in the cache is current, so e's pivot and forward values
  // follow from theirs. The parent's multiplier then shows whether the run gives way further; if
  // so it is freed too, and so on up the run. Guesses only: the next round checks each with the
  // new lambda (and refixes what should not have been freed).
  static constexpr int kMaxExtensions = 32;
  void extend_freed_tops(int from, T l0, T l1) {
    const T tol = settings_.feasibility_tol;
    const int end = changes_ < kChangeLog ? changes_ : kChangeLog;
    int budget = kMaxExtensions;
    for (int c = from; c < end && budget > 0; ++c) {
      int e = changed_[c];
      if (status_[e] != kFree || e == root_) continue;
      // e's pivot d and forward values (u: of E', fr: of r without the parent's term) from its
      // children as the cache has them: a fixed child (inverse pivot 0) adds its bound to r; a
      // free one is its component's top, whose forward value of r is x_ times its pivot less the
      // term of e's bound, which is no longer fixed.
      T d = hd_[e], u0 = e0_[e], u1 = e1_[e], fr = e == sh0_ ? -g0_ : T(0);
      const auto absorb_children = [&](int node, int skip, T node_bound) {
        for_each_child(node, [&](int ch) {
          if (ch == skip) return;
          const T rt = edge_w_[ch] * inv_piv_[ch];
          d -= edge_w_[ch] * rt;
          u0 += rt * fy0_[ch];
          u1 += rt * fy1_[ch];
          fr += edge_w_[ch] * x_[ch] - rt * edge_w_[ch] * node_bound;
        });
      };
      absorb_children(e, -1, z_[e]);
      for (;;) {
        const int f = parent_[e];
        if (f < 0 || status_[f] == kFree || !(d > T(0))) break;
        const T ze = (fr + edge_w_[e] * z_[f] - u0 * l0 - u1 * l1) / d;
        if (lb(e) - ze > tol || ze - ub(e) > tol) break;  // e would not stay free
        T gf = hd_[f] * z_[f] + (e0_[f] * l0 + e1_[f] * l1);
        if (f == sh0_) gf += g0_;
        if (parent_[f] >= 0) gf -= edge_w_[f] * z_[parent_[f]];
        for_each_child(f, [&](int ch) { gf -= edge_w_[ch] * (ch == e ? ze : z_[ch]); });
        if (!(T(status_[f]) * gf < T(0)) || budget-- <= 0 || changes_ >= kChangeLog) break;
        const T zf = z_[f];
        log_status(f, kFree);
        // f becomes the top, with e (and its subtree) below it.
        const T rt = edge_w_[e] / d;
        const T fr_e = fr;
        d = hd_[f] - edge_w_[e] * rt;
        u0 = e0_[f] + rt * u0;
        u1 = e1_[f] + rt * u1;
        fr = (f == sh0_ ? -g0_ : T(0)) + rt * fr_e;
        absorb_children(f, e, zf);
        e = f;
      }
    }
  }

  // A round over the cached solve: lambda, z, the bound multipliers (the gradient H z + g + E'
  // lambda on the fixed set), and the status changes the point calls for, logged for the next
  // round. Where there are none, this point's KKT residuals and objective are measured too
  // (start_kkt_).
  bool round_pass(bool& changed) {
    const T tol = settings_.feasibility_tol;
    schur_[0][0] = tot_[0] + half_inv_rho_;
    schur_[0][1] = schur_[1][0] = tot_[1];
    schur_[1][1] = tot_[2] + half_inv_rho_;
    ex_[0] = tot_[3];
    ex_[1] = tot_[4];
    T null_shift = T(0);
    kkt_multipliers(rhs_, -g0_, lambda_, null_shift);
    exact_ = false;
    start_kkt_valid_ = false;
    const T l0 = lambda_[0], l1 = lambda_[1];
    const int nv = nv_;
    // A tail whose values the last update left alone, hanging from a fixed root, with its row's
    // multiplier unchanged to the bit, has this pass's z and multipliers already: a soft fallback
    // with one branch's box saturated keeps that whole tail fixed, round after round.
    bool skip[2] = {false, false};
    const bool root_fixed = status_[root_] != kFree;
    for (int b = 0; b < rows_ && ntail_ > 0; ++b)
      skip[b] = root_fixed && !(stale_ & (1u << b)) && lambda_[b] == pass_l_[b];
    pass_l_[0] = l0;
    pass_l_[1] = l1;
    stale_ = 0;
    const auto chain_lo = [&](int c) { return c < 2 ? c * ntail_ : sh0_; };
    const auto chain_hi = [&](int c) { return c < 2 ? (c + 1) * ntail_ : nv; };
    const int first_chain = ntail_ > 0 ? 0 : 2;
    const auto live = [&](int c) { return c == 2 || (c < rows_ && !skip[c]); };
    T check = T(0);  // NaN or infinity anywhere makes the sum non-finite
    for (int c = first_chain; c < 3; ++c)
      if (live(c))
        for (int i = chain_lo(c); i < chain_hi(c); ++i) {
          const T zi = x_[i] - y0_[i] * l0 - y1_[i] * l1;  // the bound where fixed
          z_[i] = zi;
          check += zi;
        }
    // The decisions read this round's z_: a newly fixed variable gets its bound after the loop.
    changed = false;
    const int logged = changes_;
    T worst_viol = T(0);
    for (int c = first_chain; c < 3; ++c) {
      if (!live(c)) {
        if (c < rows_ && chain_viol_[c] > worst_viol) worst_viol = chain_viol_[c];
        continue;
      }
      const T viol_before = worst_viol;
      if (c < 2) worst_viol = T(0);
      const int lo = chain_lo(c), hi = chain_hi(c);
      for (int i = lo; i < hi; ++i) {
        const std::int8_t st = status_[i];
        if (st == kFree) {
          mu_[i] = T(0);
          const T zi = z_[i], below = lb(i) - zi, above = zi - ub(i);
          if (below > worst_viol) worst_viol = below;
          if (above > worst_viol) worst_viol = above;
          if (below > tol) {
            log_status(i, kLower, false);
            changed = true;
          } else if (above > tol) {
            log_status(i, kUpper, false);
            changed = true;
          }
          continue;
        }
        // Inside a chain node i's parent is i + 1 and its child i - 1 (as gradient() has it, term
        // for term); a chain's ends (a tail's hangs from the root, the shared chain starts at q0's
        // node and ends at the root) take the general form.
        const T gr = i > lo && i + 1 < hi
                         ? hd_[i] * z_[i] + (e0_[i] * l0 + e1_[i] * l1) - edge_w_[i] * z_[i + 1] -
                               edge_w_[i - 1] * z_[i - 1]
                         : gradient(i, l0, l1);
        const T m = T(st) * gr;  // status_: +1 lower, -1 upper
        mu_[i] = m;
        check += m;
        if (m < T(0)) {
          log_status(i, kFree, false);
          mu_[i] = T(0);
          changed = true;
        }
      }
      if (c < 2) {
        chain_viol_[c] = worst_viol;
        if (viol_before > worst_viol) worst_viol = viol_before;
      }
    }
    if (!is_finite(check)) return false;
    for (int c = logged; c < changes_ && c < kChangeLog; ++c) {
      const int p = changed_[c];
      if (status_[p] != kFree) z_[p] = bound(p);
    }
    if (changed) {
      extend_freed_tops(logged, l0, l1);
      return true;
    }
    // Clean: fixed variables sit on their bounds with mu = the gradient, so their stationarity
    // and complementarity terms are 0 by construction, and no multiplier has the wrong sign.
    KktResiduals<T> k;
    k.primal = worst_viol;
    T row[2] = {T(0), T(0)}, row_scale[2] = {T(0), T(0)}, obj = T(0);
    for (int c = first_chain; c < 3; ++c) {
      if (c < 2 && c >= rows_) continue;
      const int lo = chain_lo(c), hi = chain_hi(c);
      for (int i = lo; i < hi; ++i) {
        const T zi = z_[i];
        row[0] += e0_[i] * zi;
        row[1] += e1_[i] * zi;
        row_scale[0] += std::fabs(e0_[i] * zi);
        row_scale[1] += std::fabs(e1_[i] * zi);
        const int par = parent_[i];
        if (par >= 0) {
          const T d = z_[par] - zi;
          obj += T(0.5) * edge_w_[i] * d * d;
        }
        if (status_[i] != kFree) continue;
        const T gr = i > lo && i + 1 < hi
                         ? hd_[i] * zi + (e0_[i] * l0 + e1_[i] * l1) - edge_w_[i] * z_[i + 1] -
                               edge_w_[i - 1] * z_[i - 1]
                         : gradient(i, l0, l1);
        k.stationarity = max_abs(k.stationarity, gr);
      }
    }
    // The local updates' sums (tot_) round more than a sweep's (each update adds the rounding of
    // E x_ over its spans): where a row's residual shows it beyond a few ulps of the row's own
    // terms, the start sums the cache afresh and runs one more round.
    start_loose_ = false;
    for (int r = 0; r < rows_; ++r) {
      const T sl = soft_ ? -lambda_[r] * half_inv_rho_ : T(0);
      const T res = row[r] + sl - rhs_[r];
      k.primal = max_abs(k.primal, res);
      const T scale = row_scale[r] + std::fabs(sl) + std::fabs(rhs_[r]);
      if (sums_updated_ && std::fabs(res) > T(64) * std::numeric_limits<T>::epsilon() * scale)
        start_loose_ = true;
    }
    const T zs = z_[sh0_];
    obj += T(0.5) * T(branches_) * qp_->h0 * zs * zs + g0_ * zs;
    if (soft_)
      for (int b = 0; b < branches_; ++b) obj += qp_->rho * slack(b) * slack(b);
    if (!is_finite(obj + k.stationarity)) return false;
    start_kkt_ = k;
    start_objective_ = obj;
    start_kkt_valid_ = true;
    return true;
  }

  // From the (possibly warm) working set to a dual-feasible start for the Goldfarb–Idnani loop.
  // First a few primal-dual active-set rounds (fix every violated bound, free every negative
  // multiplier, re-solve): from a cold start they find most of the final working set in a handful
  // of equality solves, where adding bounds one by one would take one iteration each. They carry no
  // guarantee, so they are capped; then bounds with negative multipliers are dropped until none is
  // left, which is the dual-feasible point the loop needs.
  SolveStatus start_dual_feasible(int& iterations, bool& clean) {
    const T tol = settings_.feasibility_tol;
    bool first = true;  // the statuses came from outside: refactor in full once
    for (int round = 0; round < kActiveSetRounds; ++round) {
      if (!repair_rank() || !update_cached_solve(first)) return SolveStatus::NumericalFailure;
      first = false;
      bool changed = false;
      if (cache_valid_) {
        if (!round_pass(changed)) return SolveStatus::NumericalFailure;
        if (!changed) {
          if (start_loose_) {  // one more round, from sums summed afresh
            resum_cache();
            continue;
          }
          clean = true;
          return SolveStatus::Optimal;
        }
        if (++iterations > max_iterations_) return SolveStatus::IterationLimit;
        continue;
      }
      // Grounded (nothing fixed, w_prev = 0): the null shift joins the solve; the full path.
      if (!solve_working_set(false)) return SolveStatus::NumericalFailure;
      for (int i = 0; i < nv_; ++i) {
        if (status_[i] != kFree) {
          if (mu_[i] < T(0)) {
            log_status(i, kFree);
            changed = true;
          }
        } else if (lb(i) - z_[i] > tol) {  // the test of most_violated(), so `clean` is exact
          log_status(i, kLower);
          changed = true;
        } else if (z_[i] - ub(i) > tol) {
          log_status(i, kUpper);
          changed = true;
        }
      }
      if (!changed) {  // primal and dual feasible: the loop would find nothing to add
        clean = true;
        return SolveStatus::Optimal;
      }
      if (++iterations > max_iterations_) return SolveStatus::IterationLimit;
    }
    for (;;) {
      if (!repair_rank() || !sync_factor(first) || !solve_working_set(false))
        return SolveStatus::NumericalFailure;
      first = false;
      bool dropped = false;
      for (int i = 0; i < nv_; ++i)
        if (status_[i] != kFree && mu_[i] < T(0)) {
          log_status(i, kFree);
          mu_[i] = T(0);
          dropped = true;
        }
      if (!dropped) return SolveStatus::Optimal;
      if (++iterations > max_iterations_) return SolveStatus::IterationLimit;
    }
  }

  int most_violated() const {
    int p = -1;
    T worst = settings_.feasibility_tol;
    for (int i = 0; i < nv_; ++i) {
      if (status_[i] != kFree) continue;
      const T lo = lb(i) - z_[i], hi = z_[i] - ub(i);
      const T v = lo > hi ? lo : hi;
      if (v > worst) {
        worst = v;
        p = i;
      }
    }
    return p;
  }

  // ---- the Goldfarb–Idnani loop ---------------------------------------------------------------
  SolveStatus iterate(int& iterations) {
    for (int p = most_violated(); p >= 0; p = most_violated()) {
      const std::int8_t side = z_[p] < lb(p) ? kLower : kUpper;
      const T target = side == kLower ? lb(p) : ub(p);
      const T sign = side == kLower ? T(1) : T(-1);
      T mu_p = T(0);  // multiplier of the bound being added; grows with every step
      for (;;) {
        if (iterations >= max_iterations_) return SolveStatus::IterationLimit;
        int c[3] = {free_[0], free_[1], free_[2]};
        --c[block(p)];
        const bool dependent = !rows_independent(c);
        // Direction of (z, lambda, mu) per unit of mu_p: H dz + E' dl - N_W dmu = sign e_p.
        exact_ = false;
        back_substitute(p, sign);
        T dl[2], null_shift = T(0);
        kkt_multipliers(zero_, sign, dl, null_shift);
        if (dependent) null_shift = T(0);
        // dz (0 on fixed variables) and (H dz + E' dl) into x_, parents before children so that
        // each edge sees both ends' dz; then the multipliers' rates dmu_q = side_q x_q. dz takes
        // y0_'s place: step(i) reads y0_[i] before dz[i] is written, and the next
        // back_substitute writes all of y0_ again.
        T* const dz = y0_;
        dz[root_] = step(root_, dl, null_shift, dependent);
        x_[root_] = rows_times(root_, dl);
        for (int i = root_ - 1; i >= 0; --i) {
          const int par = parent_[i];
          const T dzi = step(i, dl, null_shift, dependent);
          dz[i] = dzi;
          x_[i] = rows_times(i, dl) - edge_w_[i] * dz[par];
          x_[par] -= edge_w_[i] * dzi;
        }
        // Dual step: the first active bound whose multiplier reaches zero.
        T t2 = std::numeric_limits<T>::infinity();
        int q_block = -1;
        for (int q = 0; q < nv_; ++q) {
          const T dmu = status_[q] == kLower ? x_[q] : (status_[q] == kUpper ? -x_[q] : T(0));
          x_[q] = dmu;
          if (dmu < T(0) && mu_[q] < t2 * -dmu) {
            t2 = mu_[q] / -dmu;
            q_block = q;
          }
        }
        // Primal step: the added bound becomes active.
        T t1 = std::numeric_limits<T>::infinity();
        if (!dependent) {
          const T dzp = dz[p];
          if (!(sign * dzp > T(0))) return SolveStatus::NumericalFailure;
          t1 = (target - z_[p]) / dzp;
        }
        if (dependent && q_block < 0) return SolveStatus::Infeasible;
        const bool full = t1 <= t2;
        const T t = full ? t1 : t2;
        // dz is 0 on fixed variables and the rates in x_ are 0 on free ones.
        for (int i = 0; i < nv_; ++i) {
          z_[i] += t * dz[i];
          mu_[i] += t * x_[i];
        }
        for (int row = 0; row < rows_; ++row) lambda_[row] += t * dl[row];
        mu_p += t;
        ++iterations;
        if (full) {
          set_status(p, side);
          z_[p] = target;
          mu_[p] = mu_p;
          if (!refresh(p)) return SolveStatus::NumericalFailure;
          break;
        }
        set_status(q_block, kFree);
        mu_[q_block] = T(0);
        if (!refresh(q_block)) return SolveStatus::NumericalFailure;
      }
    }
    return SolveStatus::Optimal;
  }

  // dz_i of the current direction (0 on fixed variables).
  T step(int i, const T dl[2], T null_shift, bool dependent) const {
    if (dependent) return T(0);
    return x_[i] - y0_[i] * dl[0] - y1_[i] * dl[1] + null_shift;
  }

  // ---- tree linear algebra --------------------------------------------------------------------
  // LDL' of H on the active set, eliminating in storage order (children first, no fill). Node j's
  // pivot d_j and forward values fy_j = (L^{-1} E')_j depend only on its active descendants, so a
  // status change at p touches p and its ancestors up to the first inactive one: an iteration
  // updates the factor along that path only, and the serial chain of divisions stays short.
  // Grounded: nothing fixed and no w_prev term, so H is a pure Laplacian (null vector 1): the root
  // leaves the factorisation and a constant shift joins the small system (kkt_multipliers).
  template <typename F>
  void for_each_child(int j, F&& f) const {
    if (j > 0 && parent_[j - 1] == j) f(j - 1);
    if (j == root_ && ntail_ > 0)
      for (int b = 0; b < rows_; ++b) {
        const int end = b * ntail_ + ntail_ - 1;
        if (end != j - 1) f(end);
      }
  }

  bool recompute_node(int j) {
    const int par = parent_[j];
    if (!act_[j]) {
      inv_piv_[j] = ratio_[j] = fy0_[j] = fy1_[j] = T(0);
      return true;
    }
    T d = hd_[j], u0 = e0_[j], u1 = e1_[j];
    for_each_child(j, [&](int c) {
      d -= edge_w_[c] * ratio_[c];
      u0 += ratio_[c] * fy0_[c];
      u1 += ratio_[c] * fy1_[c];
    });
    if (!(d > T(0))) {
      if (!(lenient_root_ && j == root_)) return false;
      d = T(1);  // placeholder until sync_factor recomputes the root
    }
    inv_piv_[j] = T(1) / d;
    ratio_[j] = par >= 0 && act_[par] ? edge_w_[j] * inv_piv_[j] : T(0);
    fy0_[j] = u0;
    fy1_[j] = u1;
    return true;
  }

  bool update_grounding() {
    const bool g = semidefinite_ && free_[0] + free_[1] + free_[2] == nv_;
    const bool changed = g != grounded_;
    grounded_ = g;
    act_[root_] = status_[root_] == kFree && !grounded_ ? 1 : 0;
    return changed;
  }

  // The whole factor in one forward sweep; a child's contribution rides in registers to its
  // parent (the next node), the tails' last entries meet at the root.
  bool full_factor() {
    update_grounding();
    T carry_d = T(0), carry0 = T(0), carry1 = T(0);
    T junction_d = T(0), junction0 = T(0), junction1 = T(0);
    for (int i = 0; i < nv_; ++i) {
      T d = hd_[i] - carry_d, u0 = e0_[i] + carry0, u1 = e1_[i] + carry1;
      if (i == root_) {
        d -= junction_d;
        u0 += junction0;
        u1 += junction1;
      }
      carry_d = carry0 = carry1 = T(0);
      if (!act_[i]) {
        inv_piv_[i] = ratio_[i] = fy0_[i] = fy1_[i] = T(0);
        continue;
      }
      if (!(d > T(0))) return false;
      const T inv = T(1) / d;
      const int par = parent_[i];
      const T rt = par >= 0 && act_[par] ? edge_w_[i] * inv : T(0);
      inv_piv_[i] = inv;
      ratio_[i] = rt;
      fy0_[i] = u0;
      fy1_[i] = u1;
      if (par == i + 1) {
        carry_d = edge_w_[i] * rt;
        carry0 = rt * u0;
        carry1 = rt * u1;
      } else if (par >= 0) {
        junction_d += edge_w_[i] * rt;
        junction0 += rt * u0;
        junction1 += rt * u1;
      }
    }
    return true;
  }

  // full_factor, working_set_rhs and the forward half of back_substitute(-1) in one ascending
  // sweep: a node's right-hand side takes its fixed neighbours' bounds (a parent's read from its
  // status, as it comes later), and its forward value rides to the parent with the factor's.
  bool factor_forward(T e[2]) {
    update_grounding();
    T e0 = rhs_[0], e1 = rhs_[1];
    T junction_d = T(0), junction0 = T(0), junction1 = T(0), junction_x = T(0);
    // Chain by chain (the tails, then the shared values): inside a chain node i's parent is i + 1;
    // a tail's last node hangs from the root (the junction), the shared chain ends at the root.
    const int chains = ntail_ > 0 ? rows_ + 1 : 1;
    for (int c = 0; c < chains; ++c) {
      const bool shared = c + 1 == chains;
      const int lo = shared ? sh0_ : c * ntail_, hi = shared ? nv_ : lo + ntail_;
      T carry_d = T(0), carry0 = T(0), carry1 = T(0), carry_x = T(0);
      for (int i = lo; i < hi; ++i) {
        const bool last = i + 1 == hi;
        const int par = last ? (shared ? -1 : root_) : i + 1;
        T d = hd_[i] - carry_d, u0 = e0_[i] + carry0, u1 = e1_[i] + carry1, v = carry_x;
        if (shared && last) {
          d -= junction_d;
          u0 += junction0;
          u1 += junction1;
          v += junction_x;
        }
        carry_d = carry0 = carry1 = carry_x = T(0);
        const std::int8_t st = status_[i];
        if (st != kFree) {
          const T zi = fix_on_bound(i, e0, e1);
          inv_piv_[i] = ratio_[i] = fy0_[i] = fy1_[i] = x_[i] = T(0);
          if (par >= 0 && status_[par] == kFree) {  // the bound's term in the parent's r
            if (last)
              junction_x += edge_w_[i] * zi;
            else
              carry_x = edge_w_[i] * zi;
          }
          continue;
        }
        if (!act_[i]) {  // the grounded root
          inv_piv_[i] = ratio_[i] = fy0_[i] = fy1_[i] = x_[i] = T(0);
          continue;
        }
        if (!(d > T(0))) return false;
        const T inv = T(1) / d;
        const T rt = par >= 0 && act_[par] ? edge_w_[i] * inv : T(0);
        inv_piv_[i] = inv;
        ratio_[i] = rt;
        fy0_[i] = u0;
        fy1_[i] = u1;
        if (shared && i == lo) v -= g0_;  // q0 acts on the first shared value
        if (par >= 0 && status_[par] != kFree) v += edge_w_[i] * bound(par);
        x_[i] = v;
        if (!last) {
          carry_d = edge_w_[i] * rt;
          carry0 = rt * u0;
          carry1 = rt * u1;
          carry_x = rt * v;
        } else if (par >= 0) {
          junction_d += edge_w_[i] * rt;
          junction0 += rt * u0;
          junction1 += rt * u1;
          junction_x += rt * v;
        }
      }
    }
    e[0] = e0;
    e[1] = e1;
    return true;
  }

  // Node j's activity changed: its children's factors towards it, then j and its active ancestors.
  bool update_activity(int j) {
    for_each_child(j, [&](int c) { ratio_[c] = act_[j] ? edge_w_[c] * inv_piv_[c] : T(0); });
    if (!recompute_node(j)) return false;
    for (int k = parent_[j]; k >= 0 && act_[k]; k = parent_[k])
      if (!recompute_node(k)) return false;
    return true;
  }

  // After set_status(p, ...).
  bool refresh(int p) {
    const bool root_changed = update_grounding();
    if (!update_activity(p)) return false;
    return !root_changed || p == root_ || update_activity(root_);
  }

  // With the factor current: Y_r = H^{-1} E_r', x_ = H^{-1} r for a third right-hand side
  // (p >= 0: sign e_p; p < 0: x_ as given on free variables), S = E Y + D and E x_. A node's
  // parent is the next node or, for a tail's last entry, the root, so both ride in registers.
  void back_substitute(int p, T sign, bool forward_done = false) {
    if (forward_done) {
    } else if (p >= 0) {
      for (int i = 0; i < nv_; ++i) x_[i] = T(0);
      if (act_[p]) {  // forward values of e_p live on p's path to the first inactive ancestor
        x_[p] = sign;
        for (int k = p; parent_[k] >= 0 && ratio_[k] != T(0); k = parent_[k])
          x_[parent_[k]] = ratio_[k] * x_[k];
      }
    } else {
      // Chains in ascending index, each node's parent the next one but for the tails' last
      // entries, which hang from the root (the junction); the root is the last node.
      T carry = T(0), junction = T(0);
      const auto chain = [&](int lo, int hi) {  // lo .. hi - 1; the last one's share stays in carry
        for (int i = lo; i < hi; ++i) {
          const T v = act_[i] ? x_[i] + carry : T(0);
          x_[i] = v;
          carry = ratio_[i] * v;
        }
      };
      for (int b = 0; b < rows_ && ntail_ > 0; ++b) {
        chain(b * ntail_, b * ntail_ + ntail_);
        if (parent_[b * ntail_ + ntail_ - 1] != b * ntail_ + ntail_) {
          junction += carry;
          carry = T(0);
        }
      }
      chain(sh0_, root_);
      const T v = x_[root_] + carry + junction;
      x_[root_] = act_[root_] ? v : T(0);
    }
    const int r = root_;
    const T r0 = fy0_[r] * inv_piv_[r], r1 = fy1_[r] * inv_piv_[r], r2 = x_[r] * inv_piv_[r];
    y0_[r] = r0;
    y1_[r] = r1;
    x_[r] = r2;
    T s00 = e0_[r] * r0, s01 = e0_[r] * r1, s11 = e1_[r] * r1;
    T ex0 = e0_[r] * r2, ex1 = e1_[r] * r2;
    // Segment by segment, in descending index (the order of the sums): the shared values below
    // the root, then the tails, whose last entries hang from the root. Each node's parent is the
    // next node, whose values ride in b0..b2. In tail 0 row 1 has no entry and no forward value
    // (e1_ = fy1_ = 0), in tail 1 row 0: the terms those zeros would add are left out, which
    // changes no bit of the result.
    T b0 = r0, b1 = r1, b2 = r2;
    for (int i = r - 1; i >= sh0_; --i) {
      const T inv = inv_piv_[i], rt = ratio_[i];
      b0 = fy0_[i] * inv + rt * b0;
      b1 = fy1_[i] * inv + rt * b1;
      b2 = x_[i] * inv + rt * b2;
      y0_[i] = b0;
      y1_[i] = b1;
      x_[i] = b2;
      s00 += e0_[i] * b0;
      s01 += e0_[i] * b1;
      s11 += e1_[i] * b1;
      ex0 += e0_[i] * b2;
      ex1 += e1_[i] * b2;
    }
    b0 = r0;
    b1 = r1;
    b2 = r2;
    for (int i = sh0_ - 1; i >= ntail_; --i) {  // tail 1
      const T inv = inv_piv_[i], rt = ratio_[i];
      b0 = rt * b0;
      b1 = fy1_[i] * inv + rt * b1;
      b2 = x_[i] * inv + rt * b2;
      y0_[i] = b0;
      y1_[i] = b1;
      x_[i] = b2;
      s11 += e1_[i] * b1;
      ex1 += e1_[i] * b2;
    }
    b0 = r0;
    b1 = r1;
    b2 = r2;
    for (int i = ntail_ - 1; i >= 0; --i) {  // tail 0
      const T inv = inv_piv_[i], rt = ratio_[i];
      b0 = fy0_[i] * inv + rt * b0;
      b1 = rt * b1;
      b2 = x_[i] * inv + rt * b2;
      y0_[i] = b0;
      y1_[i] = b1;
      x_[i] = b2;
      s00 += e0_[i] * b0;
      s01 += e0_[i] * b1;
      ex0 += e0_[i] * b2;
    }
    schur_[0][0] = s00 + half_inv_rho_;
    schur_[0][1] = schur_[1][0] = s01;
    schur_[1][1] = s11 + half_inv_rho_;
    ex_[0] = ex0;
    ex_[1] = ex1;
  }

  // Multipliers of the rows (and the null shift when grounded) for the third right-hand side of
  // the last sweep: solves S l = E x - e, or when grounded [-S v; v' 0][l; c] = [e - E x; 1'r].
  void kkt_multipliers(const T e[2], T sum_r, T l[2], T& null_shift) const {
    T K[3][3], rhs[3], sol[3] = {T(0), T(0), T(0)};
    const int m = rows_ + (grounded_ ? 1 : 0);
    for (int r = 0; r < rows_; ++r) {
      for (int c = 0; c < rows_; ++c) K[r][c] = grounded_ ? -schur_[r][c] : schur_[r][c];
      rhs[r] = grounded_ ? e[r] - ex_[r] : ex_[r] - e[r];
      if (grounded_) K[r][rows_] = K[rows_][r] = null_row_[r];
    }
    if (grounded_) {
      K[rows_][rows_] = T(0);
      rhs[rows_] = sum_r;
    }
    small_solve(K, rhs, sol, m);
    l[0] = sol[0];
    l[1] = rows_ == 2 ? sol[1] : T(0);
    null_shift = grounded_ ? sol[rows_] : T(0);
  }

  // Gaussian elimination with partial pivoting, m <= 3.
  static void small_solve(T K[3][3], T rhs[3], T sol[3], int m) {
    int perm[3] = {0, 1, 2};
    for (int c = 0; c < m; ++c) {
      int best = c;
      for (int r = c + 1; r < m; ++r)
        if (std::fabs(K[perm[r]][c]) > std::fabs(K[perm[best]][c])) best = r;
      const int tmp = perm[c];
      perm[c] = perm[best];
      perm[best] = tmp;
      const int pr = perm[c];
      for (int r = c + 1; r < m; ++r) {
        const int rr = perm[r];
        const T f = K[rr][c] / K[pr][c];
        for (int cc = c; cc < m; ++cc) K[rr][cc] -= f * K[pr][cc];
        rhs[rr] -= f * rhs[pr];
      }
    }
    for (int c = m - 1; c >= 0; --c) {
      const int pr = perm[c];
      T s = rhs[pr];
      for (int cc = c + 1; cc < m; ++cc) s -= K[pr][cc] * sol[cc];
      sol[c] = s / K[pr][c];
    }
  }

  // The working set's right-hand sides: x_ <- r = -g - H_FW z_W on the free variables (0 on the
  // fixed, whose z_ becomes their bound) and e = rhs - E_W z_W. One pass, parents first (every
  // parent has a larger index): node i's own entry, then its edge to the parent, whose entry is
  // already set.
  void working_set_rhs(T e[2]) {
    T e0 = rhs_[0], e1 = rhs_[1];
    for (int i = root_; i >= 0; --i) {
      const std::int8_t st = status_[i];
      if (st != kFree) fix_on_bound(i, e0, e1);
      x_[i] = T(0);  // -g lives on one node only: added after the pass
      if (i == root_) continue;
      const int par = parent_[i];
      const bool par_free = status_[par] == kFree;
      if (st == kFree && !par_free) x_[i] += edge_w_[i] * z_[par];
      if (par_free && st != kFree) x_[par] += edge_w_[i] * z_[i];
    }
    if (status_[sh0_] == kFree) x_[sh0_] -= g0_;
    e[0] = e0;
    e[1] = e1;
  }

  // Equality-constrained optimum of the current working set: z (free), lambda, and mu (fixed).
  bool solve_working_set(bool refactor) {
    cache_valid_ = false;
    T e[2];
    working_set_rhs(e);
    if (refactor && !full_factor()) return false;
    back_substitute(-1, T(0));
    T null_shift = T(0);
    kkt_multipliers(e, -g0_, lambda_, null_shift);  // grounded: nothing fixed, so 1'r = -g0
    // z on the free variables and, in the same pass, x_ <- H z + g + E' lambda (whose entries on
    // fixed variables are the multipliers). Parents first: a node's x_ still holds its solution
    // value when it is visited (only its children, visited later, subtract from it).
    const T l0 = lambda_[0], l1 = lambda_[1];
    {
      const int r = root_;
      if (status_[r] == kFree) z_[r] = x_[r] - y0_[r] * l0 - y1_[r] * l1 + null_shift;
      x_[r] = hd_[r] * z_[r] + (e0_[r] * l0 + e1_[r] * l1);
    }
    for (int i = root_ - 1; i >= 0; --i) {
      const int par = parent_[i];
      const T zi = status_[i] == kFree ? x_[i] - y0_[i] * l0 - y1_[i] * l1 + null_shift : z_[i];
      z_[i] = zi;
      x_[i] = hd_[i] * zi + (e0_[i] * l0 + e1_[i] * l1) - edge_w_[i] * z_[par];
      x_[par] -= edge_w_[i] * zi;
    }
    x_[sh0_] += g0_;  // g is q0 on U_j[0] = s_0 only
    T check = T(0);  // NaN or infinity anywhere makes the sum non-finite
    for (int q = 0; q < nv_; ++q) {
      mu_[q] = status_[q] == kLower ? x_[q] : (status_[q] == kUpper ? -x_[q] : T(0));
      check += z_[q] + mu_[q];
    }
    exact_ = true;
    return is_finite(check);
  }

  // ---- the point in the expanded layout --------------------------------------------------------
  T expanded_z(int b, int s) const { return z_[merged_index(b, s)]; }
  // A shared variable's bound multiplier goes to branch u; the coupling row absorbs the rest.
  T expanded_mu(int b, int s) const {
    const int i = merged_index(b, s);
    if (status_[i] == kFree || (i >= sh0_ && b != 0)) return T(0);
    return status_[i] == kLower ? mu_[i] : -mu_[i];
  }
  T slack(int b) const {
    if (!soft_) return T(0);
    if (collapsed_) return qp_->rhs[b] - expanded_row_dot(b);
    return -lambda_[b] * half_inv_rho_;
  }
  T stability_multiplier(int b) const {
    if (!collapsed_) return lambda_[b];
    return soft_ ? T(-2) * qp_->rho * slack(b) : lambda_[0] / T(2);
  }
  // Row s of the coupling (+1 on U_u[s], -1 on U_l[s]): branch u's stationarity defines it.
  T coupling_multiplier(int s) const {
    return -(expanded_gradient(0, s) + qp_->A(s) * stability_multiplier(0) - expanded_mu(0, s));
  }
  T expanded_row_dot(int b) const {
    T sum = T(0);
    for (int s = 0; s < qp_->horizon; ++s) sum += qp_->A(s) * expanded_z(b, s);
    return sum;
  }
  // (P z + q) at U_b[s].
  T expanded_gradient(int b, int s) const {
    const CondensedQp<T, NMax>& qp = *qp_;
    const int N = qp.horizon;
    const T zs = expanded_z(b, s);
    T gr = T(0);
    if (s > 0) gr += qp.diff_weight * (zs - expanded_z(b, s - 1));
    if (s + 1 < N) gr += qp.diff_weight * (zs - expanded_z(b, s + 1));
    if (s == 0) gr += qp.h0 * zs + qp.q0;
    return gr;
  }

  // KKT residuals and objective of the expanded problem. They are evaluated in the merged
  // coordinates, where they are the same numbers: the expanded point repeats each shared value in
  // both branches, and the coupling multipliers (coupling_multiplier) make branch u's rows of a
  // shared value exact, leaving branch l's rows equal to the merged ones.
  // gradient_current: x_ already holds H z + g + E' lambda of the current (z, lambda), as
  // solve_working_set leaves it (the same expression, so the same numbers).
  void compute_kkt(SolveResult<T>& res, bool gradient_current) const {
    KktResiduals<T> k;
    T obj = T(0), grad_sum = T(0);
    // x_ <- H z + g + E' lambda, parents before children (as in solve_working_set).
    if (!gradient_current) x_[root_] = hd_[root_] * z_[root_] + g(root_) + rows_times(root_, lambda_);
    for (int i = root_ - 1; i >= 0; --i) {
      const int par = parent_[i];
      if (!gradient_current) {
        x_[i] = hd_[i] * z_[i] + g(i) + rows_times(i, lambda_) - edge_w_[i] * z_[par];
        x_[par] -= edge_w_[i] * z_[i];
      }
      const T d = z_[par] - z_[i];
      obj += T(0.5) * edge_w_[i] * d * d;
    }
    obj += T(0.5) * T(branches_) * qp_->h0 * z_[sh0_] * z_[sh0_] + g0_ * z_[sh0_];
    T row[2] = {T(0), T(0)};
    for (int i = 0; i < nv_; ++i) {
      const T zi = z_[i], lo = lb(i), hi = ub(i);
      row[0] += e0_[i] * zi;
      row[1] += e1_[i] * zi;
      const T m = status_[i] == kLower ? mu_[i] : (status_[i] == kUpper ? -mu_[i] : T(0));
      k.stationarity = max_abs(k.stationarity, x_[i] - m);
      const T viol = zi < lo ? lo - zi : (zi > hi ? zi - hi : T(0));
      if (viol > k.primal) k.primal = viol;
      const T gap = m > T(0) ? zi - lo : (m < T(0) ? hi - zi : T(0));
      k.complementarity = max_abs(k.complementarity, m * gap);
      if (status_[i] != kFree && -mu_[i] > k.dual_sign) k.dual_sign = -mu_[i];
      grad_sum += x_[i];
    }
    for (int r = 0; r < rows_; ++r) {
      const T sl = soft_ ? -lambda_[r] * half_inv_rho_ : T(0);
      k.primal = max_abs(k.primal, row[r] + sl - rhs_[r]);
    }
    if (soft_) {
      for (int b = 0; b < branches_; ++b) obj += qp_->rho * slack(b) * slack(b);
    }
    if (!is_finite(grad_sum)) k.stationarity = std::numeric_limits<T>::infinity();
    res.kkt = k;
    res.objective = obj;
  }
  static T max_abs(T m, T v) { return std::fabs(v) > m ? std::fabs(v) : m; }

  SolverSettings<T> settings_{};
  const CondensedQp<T, NMax>* qp_ = nullptr;
  bool solved_ = false;
  bool exact_ = false;  // z_, lambda_, mu_ and x_ are solve_working_set's, untouched since
  bool has_active_set_ = false;
  ControllerKind prev_kind_ = ControllerKind::Contingency;
  int prev_horizon_ = -1, prev_coupled_ = -1;
  ControllerKind tree_kind_ = ControllerKind::Contingency;
  int tree_horizon_ = -1, tree_coupled_ = -1;
  T tree_diff_weight_ = T(0), tree_h0_ = T(0);

  int nv_ = 0, nsh_ = 0, ntail_ = 0, sh0_ = 0, rows_ = 1, branches_ = 1, root_ = 0;
  int free_[3] = {0, 0, 0};  // free variables per block
  int max_iterations_ = 0;
  int changes_ = 0;                // status changes since the factor was last brought up to date
  bool lenient_root_ = false;       // sync_factor in progress: the root is recomputed at its end
  Index16 changed_[kChangeLog] = {};
  bool soft_ = false, collapsed_ = false, semidefinite_ = false, grounded_ = false;
  T half_inv_rho_ = T(0), g0_ = T(0);
  T rhs_[2] = {T(0), T(0)};
  T lambda_[2] = {T(0), T(0)};
  T tot_[5] = {T(0), T(0), T(0), T(0), T(0)};  // S = E Y (00, 01, 11) and E x_ of the cache
  bool cache_valid_ = false;       // x_, y0_, y1_, tot_ are the working set's (update_cached_solve)
  bool start_kkt_valid_ = false;   // start_kkt_ measures the start's final point
  bool cold_start_ = false;        // this solve started from nothing fixed
  bool sums_updated_ = false;      // tot_ carries local updates since its last sweep
  bool start_loose_ = false;       // ... but its row residuals are beyond rounding (round_pass)
  static constexpr unsigned kAllChains = 7u;
  unsigned changed_chains_ = 0;    // chains_of the status changes since the cache was updated
  unsigned stale_ = kAllChains;    // chains whose cached values changed since the last round_pass
  T pass_l_[2] = {T(0), T(0)};     // lambda of the last round_pass
  T chain_viol_[2] = {T(0), T(0)}; // each tail's worst bound violation in its last round_pass
  KktResiduals<T> start_kkt_{};
  T start_objective_ = T(0);
  T schur_[2][2] = {{T(0), T(0)}, {T(0), T(0)}};
  T ex_[2] = {T(0), T(0)};
  T null_row_[2] = {T(0), T(0)};
  static constexpr T zero_[2] = {T(0), T(0)};

  // Per merged variable, in elimination order.
  T e0_[kMaxVars];       // row 0 of E: the stability weight where the variable is in row 0, else 0
  T e1_[kMaxVars];       // row 1 of E
  T hd_[kMaxVars];       // diagonal of H
  T edge_w_[kMaxVars];   // weight of the edge to the parent (H_{i,parent} = -edge_w)
  T z_[kMaxVars];
  T mu_[kMaxVars];       // >= 0 multiplier of the active bound (its side in status_)
  T inv_piv_[kMaxVars];  // 1 / LDL' pivot
  T ratio_[kMaxVars];    // edge_w / pivot: the LDL' factor towards the parent, sign flipped
  mutable T x_[kMaxVars];  // right-hand sides and solutions; compute_kkt's scratch
  T fy0_[kMaxVars];      // forward values (L^{-1} E')
  T fy1_[kMaxVars];
  T y0_[kMaxVars];       // H^{-1} E'
  T y1_[kMaxVars];
  Index16 parent_[kMaxVars];
  Index16 slice_[kMaxVars];
  std::int8_t status_[kMaxVars];
  std::int8_t act_[kMaxVars];  // 1 where the variable is in the factorisation (free, not grounded)
};

}  // namespace cmpc
