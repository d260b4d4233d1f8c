// The solved plan of the hold-tail problem moves with the problem: solving the tick moved by c in
// S (state, z_prev, boxes; see translation_cases.hpp) gives the original optimum plus c in every
// element of every branch. Uses cmpc::DualActiveSetSolver; the assembled problem's own invariance
// is pinned down without a solver in test_translation_invariance.cpp.
//
// Tolerance on each plan element: 1e-9 m in double (the contract's optimum is unique), 1e-4 m in
// float. The largest errors seen: double 9e-15 m, float 7.7e-6 m.
#include <cmath>
#include <cstdint>
#include <string>

#include "cmpc/dual_active_set_solver.hpp"
#include "cmpc/mpc_formulation.hpp"
#include "test_support.hpp"
#include "translation_cases.hpp"

#include <CppUTest/TestHarness.h>

namespace {

constexpr int kN = 100;

template <typename Formulation, typename T>
double largest_plan_offset_error(T w_prev, std::uint64_t seed, double tol, int* solved_cases) {
  auto params = cmpc_test::paper_params_x<T>(cmpc::TailMode::Hold);
  params.w_prev = w_prev;
  cmpc_test::Random rng(seed);
  double worst = 0;
  // Static: the solvers hold workspaces of a few kB each.
  static cmpc::DualActiveSetSolver<T, kN> original_solver, moved_solver;
  for (cmpc::Axis axis : {cmpc::Axis::X, cmpc::Axis::Y}) {
    Formulation f;
    CHECK(f.configure(params, cmpc::GaitParams<T>{}, axis) == cmpc::Status::Ok);
    for (int n = 0; n < 40; ++n) {
      const auto tc = cmpc_test::make_translation_case<Formulation, T, kN>(f, rng);
      CHECK(tc.status == cmpc::Status::Ok);
      if (!tc.terms.feasibility.feasible) continue;
      const cmpc::SolveResult<T> a = original_solver.solve(tc.qp, cmpc::WarmStart::Cold);
      const cmpc::SolveResult<T> b = moved_solver.solve(tc.moved, cmpc::WarmStart::Cold);
      const std::string at = "tick " + std::to_string(tc.tick) + ", case " + std::to_string(n);
      CHECK_TEXT(a.status == cmpc::SolveStatus::Optimal, at.c_str());
      CHECK_TEXT(b.status == cmpc::SolveStatus::Optimal, at.c_str());
      ++*solved_cases;
      for (int j = 0; j < tc.qp.branches(); ++j) {
        for (int i = 0; i < kN; ++i) {
          const double want = double(original_solver.plan(j, i)) + double(tc.c);
          const double got = double(moved_solver.plan(j, i));
          worst = std::max(worst, std::fabs(got - want));
          DOUBLES_EQUAL_TEXT(want, got, tol, at.c_str());
        }
      }
    }
  }
  return worst;
}

template <typename T>
double check_all(double tol) {
  int solved_cases = 0;
  double worst = 0;
  for (T w_prev : {T(0), T(0.5)}) {
    worst = std::max(worst, largest_plan_offset_error<cmpc::ContingencyMpc<T, kN, 1>, T>(w_prev, 21, tol, &solved_cases));
    worst = std::max(worst, largest_plan_offset_error<cmpc::ContingencyMpc<T, kN, 3>, T>(w_prev, 22, tol, &solved_cases));
    worst = std::max(worst, largest_plan_offset_error<cmpc::RegularMpc<T, kN>, T>(w_prev, 23, tol, &solved_cases));
  }
  CHECK(solved_cases > 240);  // of 480
  return worst;
}

}  // namespace

TEST_GROUP(TranslationSolution){};

TEST(TranslationSolution, SolvedPlanMovesWithTheProblemDouble) { check_all<double>(1e-9); }
TEST(TranslationSolution, SolvedPlanMovesWithTheProblemFloat) { check_all<float>(1e-4); }
