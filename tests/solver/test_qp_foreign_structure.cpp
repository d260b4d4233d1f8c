// QP files written by other tools: the CMPC structure is recognised up to the order of the equality
// rows, a nonzero factor (of either sign) on each row, the order of entries, and P given as the
// full symmetric matrix. Every such variant of the paper's sine-run QPs (C1, N = 100, both axes)
// and of random family instances (C1/C2, n up to 3, soft ones included) solves to the same point
// as the original, within 1e-9 m (the rescaled rows differ from the originals by rounding only);
// what is truly not of the structure is refused with the reason.
#include <algorithm>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "cmpc_qp/qp_family.hpp"
#include "cmpc_qp/qp_text_format.hpp"
#include "cmpc_qp/sine_run.hpp"
#include "cmpc_tools/splitmix64.hpp"
#include "solver_test_support.hpp"

// Last: CppUTest redefines `new` for its leak detector.
#include <CppUTest/TestHarness.h>

using namespace solver_test;
using namespace cmpc::qpio;

namespace {

constexpr int kCap = 100;

// The foreign writer: rows permuted and scaled, triplets reversed, P full.
SparseQp foreign(const SparseQp& s, cmpc::tools::SplitMix64& rng) {
  SparseQp f = s;
  std::vector<int> perm(sz(s.m));
  for (int r = 0; r < s.m; ++r) perm[sz(r)] = r;
  for (int r = s.m - 1; r > 0; --r) std::swap(perm[sz(r)], perm[rng.next() % static_cast<std::uint64_t>(r + 1)]);
  const double factors[] = {-1.0, 2.0, -0.3, 7.5, 1e-3, -1e4};
  std::vector<double> factor(sz(s.m));
  for (int r = 0; r < s.m; ++r) factor[sz(r)] = factors[rng.next() % 6];
  f.Aeq.clear();
  for (const Triplet& e : s.Aeq) f.Aeq.push_back({perm[sz(e.row)], e.col, e.value * factor[sz(e.row)]});
  for (int r = 0; r < s.m; ++r) f.beq[sz(perm[sz(r)])] = s.beq[sz(r)] * factor[sz(r)];
  std::reverse(f.Aeq.begin(), f.Aeq.end());
  f.P.clear();
  for (const Triplet& e : s.P) {
    f.P.push_back(e);
    if (e.row != e.col) f.P.push_back({e.col, e.row, e.value});
  }
  std::reverse(f.P.begin(), f.P.end());
  return f;
}

// Text through the reader (which folds the full P), then canonicalise + recognise.
bool read_back(const SparseQp& s, SparseQp& parsed, CondensedDescription& d, std::string& err) {
  std::ostringstream os;
  write_header(os);
  write_instance(os, s);
  write_footer(os, 1);
  std::istringstream is(os.str());
  std::vector<SparseQp> v;
  if (!read_qp_text(is, v, &err) || v.size() != 1) return false;
  parsed = v[0];
  return recognise(parsed, d, &err);
}

struct Solved {
  SolveStatus status = SolveStatus::InvalidProblem;
  std::vector<double> z;
};

Solved solve(const CondensedDescription& d) {
  auto qp = std::make_unique<CondensedQp<double, kCap>>();
  auto solver = std::make_unique<cmpc::DualActiveSetSolver<double, kCap>>();
  std::string err;
  Solved out;
  if (!to_condensed(d, *qp, &err)) return out;
  out.status = solver->solve(*qp, WarmStart::Cold).status;
  if (out.status == SolveStatus::Optimal) out.z = point_of(*solver, *qp).z;
  return out;
}

// One instance: its foreign variant must solve to the same point with the same status.
void check_variant(const CondensedDescription& d, cmpc::tools::SplitMix64& rng, double& worst, int& optimal) {
  SparseQp s;
  std::string err;
  CHECK_TEXT(expand(d, s, &err), err.c_str());
  SparseQp parsed;
  CondensedDescription back;
  const bool ok = read_back(foreign(s, rng), parsed, back, err);
  CHECK_TEXT(ok, err.c_str());
  if (!ok) return;
  const Solved a = solve(d), b = solve(back);
  STRCMP_EQUAL(to_string(a.status), to_string(b.status));  // names, not integers, on failure
  if (a.status == SolveStatus::Optimal && b.status == SolveStatus::Optimal) {
    worst = std::fmax(worst, inf_dist(a.z, b.z));
    ++optimal;
  }
}

}  // namespace

TEST_GROUP(ForeignStructure){};

TEST(ForeignStructure, PaperSineRunQpsInAnyRowOrderScaleAndFullP) {
  cmpc::tools::SplitMix64 rng(12);
  for (cmpc::Axis axis : {cmpc::Axis::X, cmpc::Axis::Y}) {
    auto ctrl = std::make_unique<cmpc::ContingencyAxisController<double, kCap>>();
    double worst = 0.0;
    int optimal = 0, ticks = 0;
    const bool ran = run_sine<kCap>(paper_sine(axis), *ctrl,
                                    [&](const SineTick&, const CondensedQp<double, kCap>& qp, const cmpc::AxisTickOutput<double>&) {
                                      check_variant(describe(qp), rng, worst, optimal);
                                      ++ticks;
                                    });
    CHECK_TRUE(ran);
    CHECK_TRUE(ticks > 100);
    CHECK_TRUE(optimal > 100);
    std::printf("\nforeign sine %s: %d ticks, %d optimal, max |z - z_foreign| %.3g m\n",
                axis == cmpc::Axis::X ? "x" : "y", ticks, optimal, worst);
    CHECK_TRUE(worst <= 1e-9);
  }
}

TEST(ForeignStructure, RandomFamilyInstancesSoftAndCoupled) {
  cmpc::tools::SplitMix64 rng(13);
  FamilyOptions o;
  o.horizon_min = 1;
  o.horizon_max = 40;
  o.p_soft = 0.3;
  double worst = 0.0;
  int optimal = 0;
  for (std::uint64_t i = 0; i < 300; ++i) check_variant(generate_instance(instance_seed(12, i), o).qp, rng, worst, optimal);
  std::printf("\nforeign family: %d optimal of 300, max |z - z_foreign| %.3g m\n", optimal, worst);
  CHECK_TRUE(optimal > 100);
  CHECK_TRUE(worst <= 1e-9);
}

TEST(ForeignStructure, WhatIsNotOfTheStructureIsRefusedWithTheReason) {
  FamilyOptions o;
  o.p_contingency = 1.0;
  o.p_soft = 0.0;
  o.horizon_min = 5;
  o.horizon_max = 5;
  const CondensedDescription d = generate_instance(instance_seed(5, 1), o).qp;
  SparseQp s;
  std::string err;
  CHECK_TRUE(expand(d, s, &err));
  // A coupling row whose two entries are not opposite: not U_u[0] = U_l[0].
  for (Triplet& e : s.Aeq)
    if (e.row == 0 && e.col == 5) e.value = -2.0;
  SparseQp parsed;
  CondensedDescription back;
  CHECK_FALSE(read_back(s, parsed, back, err));
  STRCMP_CONTAINS("coupling", err.c_str());
  // P neither triangular nor symmetric.
  CHECK_TRUE(expand(d, s, &err));
  s.P.push_back({1, 0, 123.0});
  CHECK_FALSE(read_back(s, parsed, back, err));
  STRCMP_CONTAINS("differs from its mirror P(0,1)", err.c_str());
  // Stability weights of both signs in one row.
  CHECK_TRUE(expand(d, s, &err));
  for (Triplet& e : s.Aeq)
    if (e.row == d.coupled && e.col == 2) e.value = -e.value;
  CHECK_FALSE(read_back(s, parsed, back, err));
  CHECK_TEXT(!err.empty(), "a refusal says why");
}
