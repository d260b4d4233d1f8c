// Random tick QPs: real footstep boxes (ZmpRegionPlan) or random ones, both tails, both controllers,
// w_prev zero or positive, feasible, infeasible (kept away from the boundary) and soft.
#include "cmpc_qp/qp_family.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>

#include "cmpc/feasibility.hpp"
#include "cmpc/stability_constraint.hpp"
#include "cmpc/zmp_region_plan.hpp"

namespace cmpc::qpio {
namespace {

constexpr int kCap = 1024;

std::size_t sz(int i) { return static_cast<std::size_t>(i); }

FeasibilityReport<double> closed_form(const CondensedDescription& d) {
  // The core's closed form on a hard copy; heap-held because the capacity is large.
  auto qp = std::make_unique<CondensedQp<double, kCap>>();
  CondensedDescription hard = d;
  hard.soft = false;
  if (!to_condensed(hard, *qp, nullptr)) return {};
  return check_feasibility(*qp);
}

void footstep_boxes(SplitMix& r, double dt, CondensedDescription& d, std::string& label) {
  GaitParams<double> g;
  g.s_x = r.uniform(0.0, 0.12);
  g.s_y = r.uniform(0.04, 0.2);
  g.d_x = r.log_uniform(0.004, 0.06);
  g.d_y = r.log_uniform(0.004, 0.06);
  g.steps = r.integer(1, 10);
  g.T_ss = r.uniform(0.05, 0.3);
  g.T_ds = r.chance(0.15) ? 0.0 : r.uniform(0.02, 0.15);
  g.T_init = r.chance(0.1) ? 0.0 : r.uniform(0.05, 0.5);
  g.init_region = r.chance(0.8) ? InitRegion::Hull : InitRegion::Moving;
  g.plan_end = r.chance(0.7) ? PlanEnd::Continue : PlanEnd::Stop;
  g.first = r.chance(0.5) ? Foot::Right : Foot::Left;
  const Axis axis = r.chance(0.5) ? Axis::X : Axis::Y;
  ZmpRegionPlan<double> plan;
  if (plan.configure(g) != Status::Ok) return;  // cannot happen with the ranges above
  const int ticks = static_cast<int>(plan.walk_duration() / dt) + d.horizon;
  const int k = r.integer(0, ticks);
  for (int i = 0; i < d.horizon; ++i) {
    const Interval<double> box = plan.region(static_cast<double>(k + i) * dt, axis);
    d.lb[sz(i)] = box.lo;
    d.ub[sz(i)] = box.hi;
  }
  char buf[160];
  std::snprintf(buf, sizeof buf, " footstep(axis %s k %d s_x %.3g s_y %.3g d %.3g/%.3g T_ss %.3g T_ds %.3g)",
                axis == Axis::X ? "x" : "y", k, g.s_x, g.s_y, g.d_x, g.d_y, g.T_ss, g.T_ds);
  label += buf;
}

void random_boxes(SplitMix& r, CondensedDescription& d, std::string& label) {
  double c = r.uniform(-2.0, 2.0);
  const double step = r.log_uniform(1e-4, 0.05);
  const double width = r.log_uniform(1e-6, 0.1);
  const bool common_width = r.chance(0.3);
  const double p_point = r.chance(0.2) ? r.uniform(0.0, 0.3) : 0.0;  // lb = ub on some slices
  for (int i = 0; i < d.horizon; ++i) {
    c += r.uniform(-step, step);
    double w = common_width ? width : r.log_uniform(1e-9, width > 1e-9 ? width : 1e-9);
    if (r.chance(p_point)) w = 0.0;
    const double lo = c - r.unit() * w;
    d.lb[sz(i)] = lo;
    d.ub[sz(i)] = lo + w;
  }
  char buf[96];
  std::snprintf(buf, sizeof buf, " random-boxes(step %.3g width %.3g points %.2f)", step, width, p_point);
  label += buf;
}

// Interval of the reachable A'U per part: [sum A lb, sum A ub] over slices [begin, end).
void reach(const CondensedDescription& d, int begin, int end, double& lo, double& hi) {
  lo = hi = 0.0;
  for (int i = begin; i < end; ++i) {
    lo += d.A[sz(i)] * d.lb[sz(i)];
    hi += d.A[sz(i)] * d.ub[sz(i)];
  }
}

void draw_rhs(SplitMix& r, bool want_feasible, CondensedDescription& d) {
  const double spread = want_feasible ? 0.0 : 0.6;  // infeasible: u may leave [0, 1]
  auto u = [&] { return r.uniform(-spread, 1.0 + spread); };
  if (d.kind == ControllerKind::Regular) {
    double lo, hi;
    reach(d, 0, d.horizon, lo, hi);
    const double w = hi - lo > 1e-6 ? hi - lo : 1e-3;
    d.rhs[0] = lo + u() * (hi - lo) + (want_feasible ? 0.0 : (r.chance(0.5) ? -1.0 : 1.0) * r.unit() * w);
    d.rhs[1] = d.rhs[0];
    return;
  }
  double s_lo, s_hi, t_lo, t_hi;
  reach(d, 0, d.coupled, s_lo, s_hi);
  reach(d, d.coupled, d.horizon, t_lo, t_hi);
  const double S = s_lo + r.unit() * (s_hi - s_lo);
  d.rhs[0] = S + t_lo + u() * (t_hi - t_lo);
  d.rhs[1] = r.chance(0.1) ? d.rhs[0] : S + t_lo + u() * (t_hi - t_lo);
  if (!want_feasible && r.chance(0.5)) {
    const double w = (s_hi - s_lo) + (t_hi - t_lo) > 1e-6 ? (s_hi - s_lo) + (t_hi - t_lo) : 1e-3;
    d.rhs[r.integer(0, 1)] += (r.chance(0.5) ? -1.0 : 1.0) * r.unit() * w;
  }
}

double data_scale(const CondensedDescription& d) {
  double s = 0.0, lo = 0.0, hi = 0.0;
  for (int i = 0; i < d.horizon; ++i) s = std::max({s, std::fabs(d.lb[sz(i)]), std::fabs(d.ub[sz(i)])});
  reach(d, 0, d.horizon, lo, hi);
  return std::max(s, hi - lo);
}

}  // namespace

std::uint64_t instance_seed(std::uint64_t campaign_seed, std::uint64_t index) {
  SplitMix m(campaign_seed ^ (0xD1B54A32D192ED03ull * (index + 1)));
  return m.next();
}

FamilyInstance generate_instance(std::uint64_t seed, const FamilyOptions& o) {
  SplitMix r(seed);
  FamilyInstance out;
  CondensedDescription& d = out.qp;
  const int hmax = std::min(o.horizon_max, kCap);
  d.horizon = r.integer(std::max(1, o.horizon_min), std::max(std::max(1, o.horizon_min), hmax));
  const int N = d.horizon;
  const bool c1 = r.chance(o.p_contingency);
  d.kind = c1 ? ControllerKind::Contingency : ControllerKind::Regular;
  d.coupled = c1 ? r.integer(1, std::max(1, std::min(o.coupled_max, N))) : 0;

  // Stability weights of a LIP of random height and horizon time, either tail.
  const double omega = std::sqrt(9.81 / r.uniform(0.2, 1.0));
  const double horizon_time = r.uniform(0.5, 1.5);
  const double dt = horizon_time / N;
  const TailMode tail = r.chance(0.5) ? TailMode::Hold : TailMode::Truncated;
  {
    auto A = std::make_unique<Eigen::Matrix<double, kCap, 1>>();
    stability_weights<double, kCap>(omega, dt, N, tail, *A);
    d.A.resize(sz(N));
    for (int i = 0; i < N; ++i) d.A[sz(i)] = (*A)(i);
  }
  d.lb.assign(sz(N), 0.0);
  d.ub.assign(sz(N), 0.0);
  char buf[200];
  std::snprintf(buf, sizeof buf, "seed %llu %s N %d n %d omega %.4g T_c %.3g tail %s",
                static_cast<unsigned long long>(seed), c1 ? "C1" : "C2", N, d.coupled, omega,
                horizon_time, to_string(tail));
  out.label = buf;
  const bool footstep = r.chance(o.p_footstep);
  if (footstep) footstep_boxes(r, dt, d, out.label);
  else random_boxes(r, d, out.label);

  // Cost (the core's form: diff_weight 2; sometimes another weight to exercise the scaling).
  d.diff_weight = r.chance(0.8) ? 2.0 : r.log_uniform(0.1, 10.0);
  const double w_prev = r.chance(o.p_w_prev) ? r.log_uniform(1e-3, 1e3) : 0.0;
  const double width0 = d.ub[0] - d.lb[0];
  const double z_prev = 0.5 * (d.lb[0] + d.ub[0]) + r.uniform(-1.0, 1.0) * (width0 + 1e-3);
  d.h0 = 2.0 * w_prev;
  d.q0 = -2.0 * w_prev * z_prev;

  // Right-hand sides, redrawn until the verdict is the wanted one and far from the boundary.
  const bool want_feasible = !r.chance(o.p_infeasible);
  const double scale = data_scale(d);
  FeasibilityReport<double> f{};
  for (int attempt = 0; attempt < 64; ++attempt) {
    draw_rhs(r, want_feasible, d);
    f = closed_form(d);
    if (f.feasible == want_feasible && std::fabs(f.margin) >= o.boundary_margin * scale) break;
  }
  if (std::fabs(f.margin) < o.boundary_margin * scale) {
    // Degenerate boxes with no interior (e.g. every slice a point): move rhs clearly outside.
    d.rhs[0] += 10.0 * o.boundary_margin * scale + 1e-3;
    d.rhs[1] = d.rhs[0] + (c1 ? 1e-3 : 0.0);
    f = closed_form(d);
  }
  out.hard_feasible = f.feasible;
  out.margin = f.margin;

  if (r.chance(o.p_soft)) {
    d.soft = true;
    // rho = rho_scale * max diag(P), as the core's fallback (rho_scale 1e6 there; smaller here too,
    // so that the slack is not always negligible).
    double maxdiag = N >= 3 ? 2.0 * d.diff_weight : (N == 2 ? d.diff_weight : 0.0);
    maxdiag = std::max(maxdiag, (N >= 2 ? d.diff_weight : 0.0) + d.h0);
    if (!(maxdiag > 0.0)) maxdiag = 1.0;
    d.rho = (r.chance(0.6) ? 1e6 : r.log_uniform(1.0, 1e6)) * maxdiag;
  }
  std::snprintf(buf, sizeof buf, " w_prev %.3g%s%s margin %.3g", w_prev,
                out.hard_feasible ? " feasible" : " infeasible", d.soft ? " soft" : "", out.margin);
  out.label += buf;
  return out;
}

}  // namespace cmpc::qpio
