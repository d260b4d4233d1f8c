// cmpc-qp: solve, check, benchmark and generate tick QPs in the "cmpc-qp 2" text format (1 is read).
//   cmpc-qp solve FILE [--warm] [--float] [--max-iter N] [--tol X]
//   cmpc-qp check FILE [--tol-x 1e-8] [--tol-obj 1e-10]
//   cmpc-qp bench FILE [--repeats 5] [--float] [--verbose]
//   cmpc-qp gen -o FILE [--count 1000 --seed 1 --n-min 3 --n-max 100 ...] [--solve]
//   cmpc-qp gen -o FILE --sine x|y [--horizon 100] [--solve]
// Exit codes (tools/qp/README.md): 0 done (check: every reference matched), 1 check failed (a
// mismatch, or no instance had a reference to compare), 2 bad input or usage, 3 the output could
// not be written (nothing is left at -o). Errors are one line on stderr.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "cmpc_tools/interrupt.hpp"
#include "cmpc/dual_active_set_solver.hpp"
#include "cmpc/feasibility.hpp"
#include "cmpc_qp/general_kkt.hpp"
#include "cmpc_qp/qp_family.hpp"
#include "cmpc_qp/qp_text_format.hpp"
#include "cmpc_qp/sine_run.hpp"
#include "cmpc_tools/atomic_output.hpp"
#include "cmpc_tools/cli.hpp"
#include "cmpc_tools/horizons.hpp"

namespace {

using namespace cmpc;
using namespace cmpc::qpio;

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

struct Loaded {
  std::vector<SparseQp> sparse;
  std::vector<CondensedDescription> condensed;
  int max_horizon = 0;
};

// Reads and recognises every instance; one line on stderr and false on the first problem.
bool load(const std::string& path, Loaded& out) {
  std::string err;
  ReadInfo info;
  if (!read_qp_file(path, out.sparse, &err, &info)) {
    std::cerr << "cmpc-qp: " << err << "\n";
    return false;
  }
  if (!info.warning.empty()) std::cerr << "cmpc-qp: warning: " << path << ": " << info.warning << "\n";
  for (SparseQp& s : out.sparse) {
    // Rows in the writer's order and scale: the KKT residuals are then those of the canonical rows.
    SparseQp canonical;
    if (!canonicalise(s, canonical, &err)) {
      std::cerr << "cmpc-qp: " << path << ":" << s.line << ": instance " << s.index
                << " is not a CMPC tick QP: " << err << "\n";
      return false;
    }
    s = std::move(canonical);
    CondensedDescription d;
    if (!recognise(s, d, &err)) {
      std::cerr << "cmpc-qp: " << path << ":" << s.line << ": instance " << s.index
                << " is not a CMPC tick QP: " << err << "\n";
      return false;
    }
    out.max_horizon = std::max(out.max_horizon, d.horizon);
    out.condensed.push_back(std::move(d));
  }
  return true;
}

double inf_dist(const std::vector<double>& a, const std::vector<double>& b) {
  double d = 0.0;
  for (std::size_t i = 0; i < a.size() && i < b.size(); ++i) d = std::fmax(d, std::fabs(a[i] - b[i]));
  return d;
}

std::string g(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}
std::string g17(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// One solve of instance i with a result in the file's layout.
struct Outcome {
  SolveStatus status = SolveStatus::InvalidProblem;
  int iterations = 0;
  double objective = kNan;
  double kkt = kNan;         // independent: on the file's general problem
  double solver_kkt = kNan;  // what the solver reported
  ExpandedPoint point;
};

template <typename T, int NMax>
Outcome solve_one(DualActiveSetSolver<T, NMax>& solver, const CondensedQp<T, NMax>& qp,
                  const CondensedDescription& d, const SparseQp& sparse, WarmStart warm) {
  Outcome o;
  const SolveResult<T> r = solver.solve(qp, warm);
  o.status = r.status;
  o.iterations = r.iterations;
  if (r.status == SolveStatus::Optimal || r.status == SolveStatus::IterationLimit) {
    auto pd = std::make_unique<PrimalDual<T, NMax>>();
    solver.primal_dual(*pd);
    o.point = expanded_point(*pd, d);
    o.objective = sparse.objective(o.point.z);
    o.kkt = general_kkt(sparse, o.point.z, o.point.lambda, o.point.mu).max();
    o.solver_kkt = static_cast<double>(r.kkt.max());
  }
  return o;
}

template <typename T, int NMax>
std::vector<std::unique_ptr<CondensedQp<T, NMax>>> condensed_all(const Loaded& in) {
  std::vector<std::unique_ptr<CondensedQp<T, NMax>>> qps;
  for (const CondensedDescription& d : in.condensed) {
    qps.push_back(std::make_unique<CondensedQp<T, NMax>>());
    std::string err;
    if (!to_condensed(d, *qps.back(), &err)) qps.back().reset();  // cannot happen: capacity chosen
  }
  return qps;
}

struct SolveOptions {
  bool warm = false;
  int max_iter = -1;
  double tol = -1.0;
};

template <typename T, int NMax>
int run_solve(const Loaded& in, const SolveOptions& opt) {
  auto qps = condensed_all<T, NMax>(in);
  auto solver = std::make_unique<DualActiveSetSolver<T, NMax>>();
  if (opt.max_iter >= 0) solver->settings().max_iterations = opt.max_iter;
  if (opt.tol > 0.0) solver->settings().feasibility_tol = static_cast<T>(opt.tol);
  int optimal = 0, infeasible = 0, other = 0;
  double max_kkt = kNan, max_dist = kNan;
  bool previous_optimal = false;
  for (std::size_t i = 0; i < qps.size(); ++i) {
    const SparseQp& s = in.sparse[i];
    const WarmStart warm = opt.warm && previous_optimal ? WarmStart::Shifted : WarmStart::Cold;
    const Outcome o = solve_one(*solver, *qps[i], in.condensed[i], s, warm);
    previous_optimal = o.status == SolveStatus::Optimal;
    double dist = kNan;
    if (o.status == SolveStatus::Optimal) {
      ++optimal;
      max_kkt = std::isnan(max_kkt) ? o.kkt : std::fmax(max_kkt, o.kkt);
      if (!s.x.empty()) {
        dist = inf_dist(o.point.z, s.x);
        max_dist = std::isnan(max_dist) ? dist : std::fmax(max_dist, dist);
      }
    } else if (o.status == SolveStatus::Infeasible) {
      ++infeasible;
    } else {
      ++other;
    }
    const double margin = check_feasibility(*qps[i]).margin;
    std::printf("instance %lld status %s iterations %d objective %s kkt %s solver_kkt %s dist %s margin %s\n",
                static_cast<long long>(s.index), to_string(o.status), o.iterations,
                g17(o.objective).c_str(), g(o.kkt).c_str(), g(o.solver_kkt).c_str(), g(dist).c_str(),
                g(margin).c_str());
  }
  std::printf("summary: instances %zu optimal %d infeasible %d other %d max_kkt %s max_dist %s\n",
              qps.size(), optimal, infeasible, other, g(max_kkt).c_str(), g(max_dist).c_str());
  return 0;
}

template <typename T, int NMax>
int run_check(const Loaded& in, double tol_x, double tol_obj) {
  auto qps = condensed_all<T, NMax>(in);
  auto solver = std::make_unique<DualActiveSetSolver<T, NMax>>();
  int compared = 0, mismatched = 0, skipped = 0;
  for (std::size_t i = 0; i < qps.size(); ++i) {
    const SparseQp& s = in.sparse[i];
    if (s.x.empty()) {
      ++skipped;
      continue;
    }
    ++compared;
    const Outcome o = solve_one(*solver, *qps[i], in.condensed[i], s, WarmStart::Cold);
    std::string why;
    if (o.status != SolveStatus::Optimal) {
      why = std::string("status ") + to_string(o.status);
    } else {
      const double dist = inf_dist(o.point.z, s.x);
      const double ref_obj = s.has_obj ? s.obj : s.objective(s.x);
      const double obj_err = std::fabs(o.objective - ref_obj) / std::fmax(1.0, std::fabs(ref_obj));
      if (!(dist <= tol_x)) why = "dist " + g(dist);
      if (!(obj_err <= tol_obj)) why += (why.empty() ? "" : ", ") + std::string("objective error ") + g(obj_err);
    }
    if (!why.empty()) {
      ++mismatched;
      std::printf("mismatch: instance %lld (line %d): %s\n", static_cast<long long>(s.index), s.line,
                  why.c_str());
    }
  }
  std::printf("check: instances %zu compared %d mismatched %d without_reference %d tol_x %s tol_obj %s\n",
              qps.size(), compared, mismatched, skipped, g(tol_x).c_str(), g(tol_obj).c_str());
  if (compared == 0) {
    // A check that compared nothing proves nothing: it must not pass.
    std::cerr << "cmpc-qp: check: no instance has a reference solution (x); nothing was compared\n";
    return 1;
  }
  return mismatched == 0 ? 0 : 1;
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return kNan;
  std::sort(v.begin(), v.end());
  auto rank = static_cast<std::size_t>(std::ceil(p * static_cast<double>(v.size())));
  if (rank < 1) rank = 1;
  return v[std::min(rank, v.size()) - 1];
}

template <typename T, int NMax>
int run_bench(const Loaded& in, int repeats, bool verbose) {
  using Clock = std::chrono::steady_clock;
  auto qps = condensed_all<T, NMax>(in);
  // The warm chain: the solver's state after the previous instance; every timed repeat starts from
  // a copy of it, so each repeat sees exactly the warm start the sequence gives.
  auto chain = std::make_unique<DualActiveSetSolver<T, NMax>>();
  auto work = std::make_unique<DualActiveSetSolver<T, NMax>>();
  std::vector<double> warm_us, cold_us, iters;
  bool previous_optimal = false;
  std::size_t sequence_starts = 0;
  for (std::size_t i = 0; i < qps.size(); ++i) {
    // A file may hold several sequences (a simulator dump: the x axis's ticks, then the y axis's):
    // an instance whose index does not follow its predecessor's starts one, and is solved cold.
    // Only the solves that are warm-started count as warm.
    const bool starts_sequence = i == 0 || in.sparse[i].index != in.sparse[i - 1].index + 1;
    if (starts_sequence) ++sequence_starts;
    const WarmStart warm = previous_optimal && !starts_sequence ? WarmStart::Shifted : WarmStart::Cold;
    double best_warm = std::numeric_limits<double>::infinity();
    double best_cold = best_warm;
    SolveResult<T> r{};
    for (int rep = 0; rep < repeats; ++rep) {
      *work = *chain;
      const auto t0 = Clock::now();
      r = work->solve(*qps[i], warm);
      const auto t1 = Clock::now();
      best_warm = std::min(best_warm, std::chrono::duration<double, std::micro>(t1 - t0).count());
    }
    for (int rep = 0; rep < repeats; ++rep) {
      const auto t0 = Clock::now();
      const SolveResult<T> rc = work->solve(*qps[i], WarmStart::Cold);
      const auto t1 = Clock::now();
      (void)rc;
      best_cold = std::min(best_cold, std::chrono::duration<double, std::micro>(t1 - t0).count());
    }
    // Advance the chain with the warm solve (the cold solves above used `work`, not the chain).
    const SolveResult<T> rw = chain->solve(*qps[i], warm);
    previous_optimal = rw.status == SolveStatus::Optimal;
    if (warm == WarmStart::Shifted) {
      warm_us.push_back(best_warm);
      iters.push_back(r.iterations);
    }
    cold_us.push_back(best_cold);
    if (verbose)
      std::printf("instance %lld status %s warm_us %s cold_us %s iterations %d\n",
                  static_cast<long long>(in.sparse[i].index), to_string(r.status), g(best_warm).c_str(),
                  g(best_cold).c_str(), r.iterations);
  }
  const double it_max = iters.empty() ? 0.0 : *std::max_element(iters.begin(), iters.end());
  std::printf("bench: instances %zu sequences %zu warm %zu warm_median_us %s warm_p99_us %s warm_max_us %s "
              "cold_median_us %s cold_max_us %s iters_median %d iters_max %d\n",
              qps.size(), sequence_starts, warm_us.size(), g(percentile(warm_us, 0.5)).c_str(),
              g(percentile(warm_us, 0.99)).c_str(),
              g(percentile(warm_us, 1.0)).c_str(), g(percentile(cold_us, 0.5)).c_str(),
              g(percentile(cold_us, 1.0)).c_str(),
              iters.empty() ? 0 : static_cast<int>(percentile(iters, 0.5)), static_cast<int>(it_max));
  return 0;
}

enum class Mode { Solve, Check, Bench };
struct RunArgs {
  Mode mode = Mode::Solve;
  SolveOptions solve{};
  double tol_x = 1e-8, tol_obj = 1e-10;
  int repeats = 5;
  bool verbose = false;
};

template <typename T, int NMax>
int run(const Loaded& in, const RunArgs& a) {
  switch (a.mode) {
    case Mode::Solve: return run_solve<T, NMax>(in, a.solve);
    case Mode::Check: return run_check<T, NMax>(in, a.tol_x, a.tol_obj);
    case Mode::Bench: return run_bench<T, NMax>(in, a.repeats, a.verbose);
  }
  return 2;
}

// The smallest capacity that holds the file: a paper file (N = 100) runs the firmware's size.
int dispatch(const Loaded& in, const RunArgs& a, bool use_float) {
  if (in.max_horizon > 400) {
    std::cerr << "cmpc-qp: horizon " << in.max_horizon << " exceeds the tool's capacity 400\n";
    return 2;
  }
  const bool small = in.max_horizon <= 100;
  if (use_float) return small ? run<float, 100>(in, a) : run<float, 400>(in, a);
  return small ? run<double, 100>(in, a) : run<double, 400>(in, a);
}

// ---- gen ------------------------------------------------------------------------------------------

struct GenOptions {
  std::string out;
  int count = 1000;
  unsigned long long seed = 1;
  FamilyOptions family{};
  std::string sine;  // "x" or "y": the closed-loop run instead of random instances
  int horizon = 100;
  bool solve = false;
};

// Our solver's answer as the reference x (only when Optimal).
template <int NMax>
bool reference_of(const CondensedDescription& d, std::vector<double>& x, double& obj) {
  auto qp = std::make_unique<CondensedQp<double, NMax>>();
  if (!to_condensed(d, *qp, nullptr)) return false;
  auto solver = std::make_unique<DualActiveSetSolver<double, NMax>>();
  const SolveResult<double> r = solver->solve(*qp, WarmStart::Cold);
  if (r.status != SolveStatus::Optimal) return false;
  auto pd = std::make_unique<PrimalDual<double, NMax>>();
  solver->primal_dual(*pd);
  x = expanded_point(*pd, d).z;
  obj = r.objective;
  return true;
}

bool write_one(QpFileWriter& w, std::int64_t k, double t, const CondensedDescription& d, bool solve) {
  std::vector<double> x;
  double obj = 0.0;
  bool have = false;
  if (solve) have = d.horizon <= 100 ? reference_of<100>(d, x, obj) : reference_of<400>(d, x, obj);
  std::string err;
  if (!w.write(k, t, d, &err, have ? &x : nullptr, have ? &obj : nullptr)) {
    std::cerr << "cmpc-qp: cannot write instance " << k << ": " << err << "\n";
    return false;
  }
  return true;
}

template <int N>
bool gen_sine(const GenOptions& o, QpFileWriter& w) {
  auto ctrl = std::make_unique<ContingencyAxisController<double, N>>();
  bool ok = true;
  const bool ran = run_sine<N>(paper_sine(o.sine == "y" ? Axis::Y : Axis::X), *ctrl,
                               [&](const SineTick& t, const CondensedQp<double, N>& qp, const AxisTickOutput<double>&) {
                                 if (ok) ok = write_one(w, t.k, t.t, describe(qp), o.solve);
                               });
  if (!ran) std::cerr << "cmpc-qp: the sine run failed to configure or tick\n";
  return ran && ok;
}

int run_gen(const GenOptions& o) {
  std::unique_ptr<cmpc::tools::AtomicFile> f;
  try {
    f = std::make_unique<cmpc::tools::AtomicFile>(o.out);  // complete or absent
  } catch (const std::exception& e) {
    std::cerr << "cmpc-qp: " << e.what() << "\n";
    return 3;
  }
  QpFileWriter w(f->stream());
  if (!o.sine.empty()) {
    bool ok = false;
    if (!cmpc::tools::dispatch_horizon(o.horizon, [&](auto n) { ok = gen_sine<decltype(n)::value>(o, w); })) {
      std::cerr << "cmpc-qp: --horizon must be one of " << cmpc::tools::supported_horizons_text()
                << " with --sine\n";
      return 2;
    }
    if (!ok) return 2;
  } else {
    for (int i = 0; i < o.count; ++i) {
      const FamilyInstance inst = generate_instance(instance_seed(o.seed, static_cast<std::uint64_t>(i)), o.family);
      if (!write_one(w, i, 0.0, inst.qp, o.solve)) return 2;
    }
  }
  w.finish();
  try {
    f->commit();
  } catch (const std::exception& e) {
    std::cerr << "cmpc-qp: " << e.what() << "\n";
    return 3;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  // SIGINT/SIGTERM: the temporary being written is removed, then the default action (complete or absent).
  cmpc::tools::install_interrupt_handlers(cmpc::tools::InterruptMode::Exit);
  CLI::App app{"cmpc-qp: solve, check, benchmark and generate CMPC tick QPs (format 'cmpc-qp 2')"};
  app.require_subcommand(1);

  std::string file;
  RunArgs args;
  SolveOptions& sopt = args.solve;
  bool use_float = false;
  auto* solve = app.add_subcommand("solve", "solve every instance (cold unless --warm) and report each");
  solve->add_option("FILE", file, "QP text file")->required();
  solve->add_flag("--warm", sopt.warm, "warm-start each instance from the previous (Shifted)");
  solve->add_flag("--float", use_float, "solve in float");
  solve->add_option("--max-iter", sopt.max_iter, "iteration cap (default: the solver's)")->check(CLI::NonNegativeNumber);
  solve->add_option("--tol", sopt.tol, "feasibility tolerance (default: the solver's)")->check(CLI::PositiveNumber);

  double& tol_x = args.tol_x;
  double& tol_obj = args.tol_obj;
  auto* check = app.add_subcommand("check", "compare with every instance's reference x and obj; exit 1 on a mismatch");
  check->add_option("FILE", file, "QP text file")->required();
  check->add_option("--tol-x", tol_x, "inf-norm tolerance on the solution")->check(CLI::PositiveNumber);
  check->add_option("--tol-obj", tol_obj, "relative objective tolerance (relative to max(1, |obj|))")->check(CLI::PositiveNumber);

  int& repeats = args.repeats;
  bool& verbose = args.verbose;
  auto* bench = app.add_subcommand("bench", "time every instance, warm along the sequence and cold (minimum of repeats)");
  bench->add_option("FILE", file, "QP text file")->required();
  bench->add_option("--repeats", repeats, "repeats per instance, the minimum is kept")->check(CLI::Range(5, 100000));
  bench->add_flag("--float", use_float, "solve in float");
  bench->add_flag("--verbose", verbose, "one line per instance");

  GenOptions gopt;
  auto* gen = app.add_subcommand("gen", "write random instances of the QP family, or the QPs of a sine run");
  gen->add_option("-o,--output", gopt.out, "output file")->required();
  gen->add_option("--count", gopt.count, "number of random instances")->check(CLI::Range(1, 10000000));
  gen->add_option("--seed", gopt.seed, "campaign seed");
  gen->add_option("--n-min", gopt.family.horizon_min, "smallest horizon")->check(CLI::Range(1, 400));
  gen->add_option("--n-max", gopt.family.horizon_max, "largest horizon")->check(CLI::Range(1, 400));
  gen->add_option("--coupled-max", gopt.family.coupled_max, "largest n")->check(CLI::Range(1, 400));
  gen->add_option("--p-c1", gopt.family.p_contingency, "probability of C1")->check(CLI::Range(0.0, 1.0));
  gen->add_option("--p-infeasible", gopt.family.p_infeasible, "probability of an infeasible hard QP")->check(CLI::Range(0.0, 1.0));
  gen->add_option("--p-soft", gopt.family.p_soft, "probability of the soft fallback form")->check(CLI::Range(0.0, 1.0));
  gen->add_option("--p-footstep", gopt.family.p_footstep, "probability of footstep-plan boxes")->check(CLI::Range(0.0, 1.0));
  gen->add_option("--sine", gopt.sine, "axis of the paper's sine closed-loop run (C1, n = 1)")->check(CLI::IsMember({"x", "y"}));
  gen->add_option("--horizon", gopt.horizon, "horizon N of the sine run: " + cmpc::tools::supported_horizons_text());
  gen->add_flag("--solve", gopt.solve, "add this solver's optimum as the reference x/obj");

  if (const int rc = cmpc::tools::parse_or_exit(app, argc, argv, "cmpc-qp: usage error: ", " (see --help)"); rc >= 0)
    return rc;

  if (*gen) {
    if (gopt.family.horizon_min > gopt.family.horizon_max) {
      std::cerr << "cmpc-qp: --n-min must not exceed --n-max\n";
      return 2;
    }
    return run_gen(gopt);
  }
  Loaded in;
  if (!load(file, in)) return 2;
  args.mode = *solve ? Mode::Solve : (*check ? Mode::Check : Mode::Bench);
  return dispatch(in, args, use_float && args.mode != Mode::Check);
}
