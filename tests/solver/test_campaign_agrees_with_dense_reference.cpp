// The randomised campaign: DualActiveSetSolver<double, 100> against the independent dense reference
// and the closed-form feasibility of feasibility.hpp, on instances of the tick-QP family drawn by
// tools/qp's generator (footstep-plan and random boxes, C1 with n = 1..3 and C2, both tails,
// w_prev = 0 and > 0, feasible, infeasible away from the boundary, soft).
//
// Tolerances (double): solution inf-norm 1e-8 m (soft QPs: 1e-8 * max(1, rho / 4e6), their
// conditioning grows with rho); objective 1e-10 relative to max(|f_ref|, 1e-6)
// (the floor: costs are squared ZMP differences, and a plan can cost ~0) plus the first-order effect
// |grad f|_1 * dist of the solutions' difference (soft QPs: rho s^2 has a large gradient, and two
// points 1e-15 apart differ by 1e-10 relative in objective); independent KKT residuals
// on the expanded problem: stationarity 1e-9 * max(1, |Pz|, |q|), primal 1e-10, complementarity
// 1e-10 * that scale; the solver's own KKT report within 1e-9 (scaled) of the independent one.
// Verdicts (optimal / infeasible) must agree exactly among solver, reference and closed form.
//
// Sizes: the dense reference costs O(N^3) per active-set step, so most instances are small:
// 6500 with N 3..20, 2500 with 21..50, 1000 with 51..100 (about 40 s under ASan). Environment:
//   CMPC_SOLVER_SEED=<u64>    another campaign seed (default below)
//   CMPC_SOLVER_SCALE=<real>  multiplies every bucket's count (e.g. 10 for a long night run)
// A failing instance is written to solver_campaign_<seed>_<index>.qp (in the test's working
// directory) and printed; replay it with `cmpc-qp solve FILE`.
#include <algorithm>
#include <chrono>
#include <cstdlib>

#include "cmpc/feasibility.hpp"
#include "cmpc_qp/qp_family.hpp"
#include "solver_test_support.hpp"

// Last: CppUTest redefines `new` for its leak detector.
#include <CppUTest/TestHarness.h>

using namespace solver_test;

namespace {

constexpr int kCap = 100;
constexpr std::uint64_t kDefaultSeed = 20240917;

struct Bucket {
  int count, n_min, n_max;
};

struct Stats {
  int instances = 0, optimal = 0, infeasible = 0, soft = 0, c1 = 0, footstep = 0, failures = 0;
  double max_dist = 0.0, max_obj_rel = 0.0, max_kkt_ratio = 0.0, max_kkt_diff = 0.0;
  double verify_seconds = 0.0;
  int max_iterations = 0, default_cap_hits = 0;
};

std::uint64_t env_seed() {
  const char* s = std::getenv("CMPC_SOLVER_SEED");
  return s ? std::strtoull(s, nullptr, 10) : kDefaultSeed;
}
double env_scale() {
  const char* s = std::getenv("CMPC_SOLVER_SCALE");
  const double v = s ? std::strtod(s, nullptr) : 1.0;
  return v > 0.0 ? v : 1.0;
}

}  // namespace

TEST_GROUP(SolverCampaign){};

TEST(SolverCampaign, RandomInstancesAgreeWithDenseReferenceAndClosedForm) {
  const std::uint64_t seed = env_seed();
  const double scale = env_scale();
  const Bucket buckets[] = {{6500, 3, 20}, {2500, 21, 50}, {1000, 51, 100}};
  auto qp = std::make_unique<CondensedQp<double, kCap>>();
  auto solver = std::make_unique<cmpc::DualActiveSetSolver<double, kCap>>();
  // The campaign checks answers, so its main solver has a cap no instance reaches; a second one with
  // the default cap (default_iteration_cap) must give the same answer on every instance.
  solver->settings().max_iterations = 5000;
  auto default_solver = std::make_unique<cmpc::DualActiveSetSolver<double, kCap>>();
  Stats st;
  std::uint64_t index = 0;
  const auto start = std::chrono::steady_clock::now();
  for (const Bucket& b : buckets) {
    cmpc::qpio::FamilyOptions opt;
    opt.horizon_min = b.n_min;
    opt.horizon_max = b.n_max;
    const int count = static_cast<int>(b.count * scale);
    const double before = st.verify_seconds;
    for (int i = 0; i < count; ++i, ++index) {
      const cmpc::qpio::FamilyInstance inst = cmpc::qpio::generate_instance(cmpc::qpio::instance_seed(seed, index), opt);
      std::string err;
      if (!cmpc::qpio::to_condensed(inst.qp, *qp, &err) || qp->validate() != cmpc::Status::Ok) {
        FAIL(("generator produced an invalid QP: " + inst.label + " " + err).c_str());
      }
      ++st.instances;
      st.soft += inst.qp.soft ? 1 : 0;
      st.c1 += inst.qp.kind == ControllerKind::Contingency ? 1 : 0;
      st.footstep += inst.label.find("footstep") != std::string::npos ? 1 : 0;
      const auto t0 = std::chrono::steady_clock::now();
      const Verified v = verify_solve(*qp, *solver);
      st.verify_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      std::string why = v.error;
      st.optimal += v.result.status == SolveStatus::Optimal ? 1 : 0;
      st.infeasible += v.result.status == SolveStatus::Infeasible ? 1 : 0;
      st.max_dist = std::fmax(st.max_dist, v.dist);
      st.max_obj_rel = std::fmax(st.max_obj_rel, v.obj_rel);
      st.max_kkt_ratio = std::fmax(st.max_kkt_ratio, v.kkt_ratio);
      st.max_kkt_diff = std::fmax(st.max_kkt_diff, v.kkt_diff);
      st.max_iterations = std::max(st.max_iterations, v.result.iterations);
      // The default settings must give the same answer, or hit their iteration cap (counted).
      const SolveResult<double> d = default_solver->solve(*qp, WarmStart::Cold);
      if (d.status == SolveStatus::IterationLimit) {
        // The default cap (4 x the variables) must suffice: a capped tick is one the firmware loses.
        ++st.default_cap_hits;
        if (why.empty())
          why = "default iteration cap reached, " + std::to_string(v.result.iterations) + " needed";
      } else if (why.empty() && d.status != v.result.status) {
        why = std::string("default settings give ") + cmpc::to_string(d.status);
      } else if (why.empty() && d.status == SolveStatus::Optimal &&
                 inf_dist(point_of(*default_solver, *qp).z, v.z) > 1e-12) {
        why = "default settings give another point";
      }
      const cmpc_ref::RefResult& ref = v.ref;
      if (!why.empty()) {
        ++st.failures;
        if (st.failures <= 5) {
          std::printf("\nFAIL campaign seed %llu index %llu: %s\n  %s\n", static_cast<unsigned long long>(seed),
                      static_cast<unsigned long long>(index), why.c_str(), inst.label.c_str());
          report_instance("solver_campaign_" + std::to_string(seed) + "_" + std::to_string(index), *qp, &ref);
        }
      }
    }
    std::printf("bucket N %d..%d: %d instances, %.1f s\n", b.n_min, b.n_max, count, st.verify_seconds - before);
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("\nsolver campaign: seed %llu instances %d (C1 %d, soft %d, footstep boxes %d) optimal %d "
              "infeasible %d failures %d\n  max dist %.3g, max objective rel %.3g, max KKT/tolerance %.3g, "
              "max |own KKT - independent| %.3g; max iterations %d; default cap reached on %d; %.1f s\n",
              static_cast<unsigned long long>(seed), st.instances, st.c1, st.soft, st.footstep, st.optimal,
              st.infeasible, st.failures, st.max_dist, st.max_obj_rel, st.max_kkt_ratio, st.max_kkt_diff, st.max_iterations,
              st.default_cap_hits, seconds);
  CHECK_TRUE(st.instances >= static_cast<int>(10000 * scale) - 1);
  CHECK_TRUE(st.infeasible > st.instances / 20);  // the campaign really exercises both verdicts
  CHECK_TRUE(st.soft > st.instances / 20);
  LONGS_EQUAL(0, st.failures);
}
