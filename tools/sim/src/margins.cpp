#include "cmpc_sim/margins.hpp"

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <fstream>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <limits>
#include <memory>
#include <thread>

#include "cmpc/mpc_formulation.hpp"

namespace cmpc::sim {

namespace {
constexpr double kTwoPi = 6.283185307179586476925286766559;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

std::string fmt_value(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}
}  // namespace

Progress::Progress(std::FILE* out, const char* label, int total)
    : out_(out), label_(label), total_(total), tty_(out && isatty(fileno(out))), t0_(Clock::now()) {}

void Progress::advance(int runs) {
  const int done = ++done_;
  runs_ += runs;
  if (!out_) return;
  std::lock_guard<std::mutex> lock(mutex_);
  const int decile = total_ > 0 ? done * 10 / total_ : 10;
  if (!tty_ && decile == last_decile_ && done != total_) return;
  last_decile_ = decile;
  const double el = seconds_since(t0_);
  // Remaining time from the mean so far: tasks differ, so it is a rough guide.
  const double eta = done > 0 ? el * (total_ - done) / done : 0.0;
  std::fprintf(out_, "%s%s: %d/%d done, %ld runs, %.1f s, ~%.0f s left%s", tty_ ? "\r" : "", label_, done, total_,
               static_cast<long>(runs_.load()), el, eta, tty_ ? "   " : "\n");
  if (tty_ && done == total_) std::fputc('\n', out_);
  std::fflush(out_);
}

double paper_table2(MarginKind kind, Axis axis, ControllerKind controller) {
  // Paper, Table II:           x: C1  x: C2  y: C1  y: C2
  static const double amp[4] = {0.15, 0.11, 0.46, 0.14};
  static const double frq[4] = {1.00, 0.80, 1.39, 1.05};
  const int i = (axis == Axis::X ? 0 : 2) + (controller == ControllerKind::Contingency ? 0 : 1);
  return kind == MarginKind::Amplitude ? amp[i] : frq[i];
}

double MarginGrid::value(int i) const {
  const double v = start + static_cast<double>(i) * step;
  return std::round(v * 1e12) / 1e12;
}

MarginGrid MarginGrid::from_range(double start, double step, double max, const std::string& step_key) {
  MarginGrid g;
  g.start = start;
  g.step = step;
  g.count = checked_grid_count(start, step, max, step_key);
  return g;
}

MarginSearchResult search_margin(const MarginGrid& grid, const std::function<RunOutcome(double)>& run) {
  MarginSearchResult r;
  for (int i = 0; i < grid.count; ++i) {
    const RunOutcome o = run(grid.value(i));
    ++r.runs;
    r.solver_disagreements += o.solver_disagreements;
    if (!o.passed) {
      r.first_fail = grid.value(i);
      r.first_fail_time = o.fail_time;
      r.first_fail_index = i;
      return r;
    }
    r.margin = grid.value(i);
  }
  return r;
}

void parallel_for(int count, int workers, const std::function<void(int)>& task) {
  std::atomic<int> next{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto worker = [&] {
    for (int i = next++; i < count; i = next++) {
      try {
        task(i);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
        next = count;
      }
    }
  };
  const int n = workers < 1 ? 1 : (workers > count ? (count > 0 ? count : 1) : workers);
  std::vector<std::thread> threads;
  for (int w = 1; w < n; ++w) threads.emplace_back(worker);
  worker();
  for (auto& t : threads) t.join();
  if (error) std::rethrow_exception(error);
}

SimConfig margin_run_config(const SimConfig& base, int steps, TailMode tail, Axis axis, double A, double f) {
  SimConfig c = base;
  c.gait.steps = steps;
  c.duration = 0.0;  // a run lasts as in contract section 5
  c.tail = tail;
  c.scenario.kind = ScenarioKind::Margin;
  c.scenario.margin.axis = axis;
  c.scenario.margin.A = A;
  c.scenario.margin.f = f;
  return c;
}

RunOutcome run_margin_case(const SimConfig& cfg, ControllerKind controller, Axis axis) {
  AxisRunOptions opt;
  opt.record_ticks = false;
  opt.stop_at_failure = true;
  opt.timing = false;
  const AxisRunResult r = run_axis(cfg, controller, axis, opt);
  return RunOutcome{!r.failed, r.fail_time, r.solver_disagreements};
}

MarginJobResult run_margin_job(const SimConfig& base, const MarginJob& job) {
  const auto t0 = Clock::now();
  const MarginsConfig& m = base.margins;
  MarginJobResult out;
  out.job = job;
  if (job.kind == MarginKind::Amplitude) {
    out.grid = MarginGrid::from_range(m.amplitude_start, m.amplitude_step, m.amplitude_max, "margins.amplitude_step");
    const double w = kTwoPi * m.amplitude_f;
    out.result = search_margin(out.grid, [&](double acc) {
      return run_margin_case(margin_run_config(base, job.steps, job.tail, job.axis, acc / (w * w), m.amplitude_f),
                             job.controller, job.axis);
    });
  } else {
    out.grid = MarginGrid::from_range(m.frequency_start, m.frequency_step, m.frequency_max, "margins.frequency_step");
    out.result = search_margin(out.grid, [&](double f) {
      return run_margin_case(margin_run_config(base, job.steps, job.tail, job.axis, m.frequency_A, f), job.controller,
                             job.axis);
    });
  }
  out.seconds = seconds_since(t0);
  return out;
}

std::vector<MarginJobResult> run_margin_sweep(const SimConfig& base, int workers, std::FILE* progress) {
  std::vector<MarginJob> jobs;
  const std::pair<const char*, int> protocols[] = {{"paper", base.margins.paper_steps},
                                                   {"sustained", base.margins.sustained_steps}};
  for (const auto& [protocol, steps] : protocols)
    for (TailMode tail : {TailMode::Hold, TailMode::Truncated})
      for (MarginKind kind : {MarginKind::Amplitude, MarginKind::Frequency})
        for (Axis axis : {Axis::X, Axis::Y})
          for (ControllerKind ctrl : {ControllerKind::Contingency, ControllerKind::Regular})
            jobs.push_back(MarginJob{protocol, steps, tail, kind, axis, ctrl});

  std::vector<MarginJobResult> results(jobs.size());
  Progress bar(progress, "margins", static_cast<int>(jobs.size()));
  parallel_for(static_cast<int>(jobs.size()), workers, [&](int i) {
    results[static_cast<std::size_t>(i)] = run_margin_job(base, jobs[static_cast<std::size_t>(i)]);
    bar.advance(results[static_cast<std::size_t>(i)].result.runs);
  });
  return results;
}

namespace {
std::string margin_cell(const MarginJobResult& r) {
  const auto& s = r.result;
  if (s.no_failure_in_grid()) return ">= " + fmt_value(r.grid.value(r.grid.count - 1)) + " (no failure in grid)";
  char when[64];
  std::snprintf(when, sizeof when, "t = %.2f s", s.first_fail_time);
  if (!s.margin) return "none: first value " + fmt_value(*s.first_fail) + " fails (" + when + ")";
  return "**" + fmt_value(*s.margin) + "** (" + fmt_value(*s.first_fail) + " fails, " + when + ")";
}
const MarginJobResult* find_result(const std::vector<MarginJobResult>& rs, const std::string& protocol, TailMode tail,
                                   MarginKind kind, Axis axis, ControllerKind ctrl) {
  for (const auto& r : rs)
    if (r.job.protocol == protocol && r.job.tail == tail && r.job.kind == kind && r.job.axis == axis &&
        r.job.controller == ctrl)
      return &r;
  return nullptr;
}
}  // namespace

std::string margin_table_markdown(const std::vector<MarginJobResult>& results, const MarginsConfig& m) {
  std::ostringstream out;
  for (const char* protocol : {"paper", "sustained"}) {
    for (TailMode tail : {TailMode::Hold, TailMode::Truncated}) {
      const MarginJobResult* any = find_result(results, protocol, tail, MarginKind::Amplitude, Axis::X, ControllerKind::Contingency);
      if (!any) continue;
      out << "\n**Protocol " << protocol << " (steps = " << any->job.steps << "), tail "
          << to_string(tail) << "**\n\n";
      out << "| margin | x: C1 | x: C2 | y: C1 | y: C2 |\n|---|---|---|---|---|\n";
      for (MarginKind kind : {MarginKind::Amplitude, MarginKind::Frequency}) {
        if (kind == MarginKind::Amplitude)
          out << "| Amplitude (f_s = " << fmt_value(m.amplitude_f) << " Hz) (m/s^2) |";
        else
          out << "| Frequency (A = " << fmt_value(m.frequency_A * 100.0) << " cm) (Hz) |";
        for (Axis axis : {Axis::X, Axis::Y})
          for (ControllerKind c : {ControllerKind::Contingency, ControllerKind::Regular}) {
            const MarginJobResult* r = find_result(results, protocol, tail, kind, axis, c);
            out << " " << (r ? margin_cell(*r) : "-") << " |";
          }
        out << "\n";
      }
    }
  }
  return out.str();
}

void write_margins_csv(const std::string& path, const std::vector<MarginJobResult>& results) {
  std::ostringstream f;
  f << "protocol,tail,kind,axis,controller,margin,first_fail,first_fail_time\n";
  for (const auto& r : results) {
    const auto& s = r.result;
    f << r.job.protocol << ',' << to_string(r.job.tail) << ',' << to_string(r.job.kind)
      << ',' << axis_name(r.job.axis) << ',' << to_string(r.job.controller) << ','
      << (s.margin ? fmt_value(*s.margin) : "") << ',' << (s.first_fail ? fmt_value(*s.first_fail) : "") << ','
      << (s.first_fail ? fmt_value(s.first_fail_time) : "") << '\n';
  }
  cmpc::tools::write_file_atomically(path, f.str());
}

std::vector<MapCell> run_margin_map(const SimConfig& base, int workers, std::FILE* progress) {
  const MapConfig& m = base.map;
  std::vector<MapCell> cells;
  for (TailMode tail : {TailMode::Hold, TailMode::Truncated})
    for (Axis axis : {Axis::X, Axis::Y})
      for (ControllerKind ctrl : {ControllerKind::Contingency, ControllerKind::Regular})
        for (int i = 0; i < m.acc_count; ++i)
          for (int j = 0; j < m.f_count; ++j) {
            MapCell c;
            c.tail = tail;
            c.axis = axis;
            c.controller = ctrl;
            c.f = m.f_count > 1 ? m.f_min + (m.f_max - m.f_min) * j / (m.f_count - 1) : m.f_min;
            c.acc = m.acc_count > 1 ? m.acc_min + (m.acc_max - m.acc_min) * i / (m.acc_count - 1) : m.acc_min;
            c.A = c.acc / ((kTwoPi * c.f) * (kTwoPi * c.f));
            cells.push_back(c);
          }
  Progress bar(progress, "map", static_cast<int>(cells.size()));
  parallel_for(static_cast<int>(cells.size()), workers, [&](int i) {
    MapCell& c = cells[static_cast<std::size_t>(i)];
    const RunOutcome o = run_margin_case(margin_run_config(base, m.steps, c.tail, c.axis, c.A, c.f), c.controller, c.axis);
    c.passed = o.passed;
    c.fail_time = o.fail_time;
    c.solver_disagreements = o.solver_disagreements;
    bar.advance(1);
  });
  return cells;
}

void write_map_csv(const std::string& path, const std::vector<MapCell>& cells) {
  std::ostringstream f;
  f << "tail,axis,controller,f,acc_amplitude,A,passed,fail_time\n";
  char buf[256];
  for (const auto& c : cells) {
    std::snprintf(buf, sizeof buf, "%s,%s,%s,%.17g,%.17g,%.17g,%d,", to_string(c.tail),
                  axis_name(c.axis), to_string(c.controller), c.f, c.acc, c.A, c.passed ? 1 : 0);
    f << buf;
    if (!c.passed) {
      std::snprintf(buf, sizeof buf, "%.17g", c.fail_time);
      f << buf;
    }
    f << '\n';
  }
  cmpc::tools::write_file_atomically(path, f.str());
}

namespace {

// Core's tick-0 QP of C1 for the margin scenario with bounds +-acc (a_0 = 0, COM at rest at 0).
template <int N, int n>
FeasibilityReport<double> tick0_qp(const SimConfig& c, Axis axis, TailMode tail, double acc,
                                   CondensedQp<double, N>& qp, double& omega) {
  auto mpc = std::make_unique<ContingencyMpc<double, N, n>>();
  AxisControllerParams<double> p;
  p.model.g = c.g;
  p.model.l = c.l;
  p.horizon_time = c.T_c;
  p.tail = tail;
  p.w_prev = c.w_prev;
  p.rho_scale = c.rho_scale;
  p.bounds.a_min = -acc;
  p.bounds.a_max = acc;
  p.bounds.j_min = c.bounds(axis).j_min;
  p.bounds.j_max = c.bounds(axis).j_max;
  const Status s = mpc->configure(p, c.gait, axis);
  if (s != Status::Ok) throw std::runtime_error(std::string("core refused the configuration: ") + to_string(s));
  TickTerms<double> terms;
  const Status a = mpc->assemble(0, AxisMeasurement<double>{}, mpc->initial_zmp(), qp, terms);
  if (a != Status::Ok) throw std::runtime_error(std::string("tick-0 assembly failed: ") + to_string(a));
  omega = mpc->omega();
  return terms.feasibility;
}

struct Tick0Sums {
  double L = 0.0, H = 0.0, W = 0.0, omega = 0.0;
  FeasibilityReport<double> report{};
};

template <int N>
Tick0Sums tick0_sums_fixed(const SimConfig& c, Axis axis, TailMode tail, double acc) {
  auto qp = std::make_unique<CondensedQp<double, N>>();
  Tick0Sums r;
  if (!cmpc::tools::dispatch_coupled(c.n, [&](auto n) {
        r.report = tick0_qp<N, decltype(n)::value>(c, axis, tail, acc, *qp, r.omega);
      }))
    throw std::runtime_error("unsupported contingency length n = " + std::to_string(c.n));
  for (int i = 0; i < N; ++i) {
    r.L += qp->A(i) * qp->lb(i);
    r.H += qp->A(i) * qp->ub(i);
    if (i >= c.n) r.W += qp->A(i) * (qp->ub(i) - qp->lb(i));
  }
  return r;
}

Tick0Sums tick0_sums(const SimConfig& c, Axis axis, TailMode tail, double acc) {
  Tick0Sums r;
  if (cmpc::tools::dispatch_horizon(c.N, [&](auto N) { r = tick0_sums_fixed<decltype(N)::value>(c, axis, tail, acc); }))
    return r;
  throw std::runtime_error("unsupported horizon N = " + std::to_string(c.N));
}

// b_u and b_l of the tick-0 envelope (a_0 = 0, bounds +-acc) by core's closed form.
std::pair<double, double> tick0_b(const SimConfig& c, Axis axis, TailMode tail, double omega, double acc) {
  DisturbanceBounds<double> bd;
  bd.a_min = -acc;
  bd.a_max = acc;
  bd.j_min = c.bounds(axis).j_min;
  bd.j_max = c.bounds(axis).j_max;
  const EnvelopeSample<double> e = make_envelope(bd, 0.0);
  return {envelope_integral(e.upper, omega, c.T_c, tail), envelope_integral(e.lower, omega, c.T_c, tail)};
}

// Smallest acc in (0, acc_sat] where excess(acc) > 0, for a nondecreasing excess; empty if none.
std::optional<double> first_excess(const std::function<double(double)>& excess, double acc_sat) {
  if (excess(0.0) > 0.0) return 0.0;
  if (!(excess(acc_sat) > 0.0)) return std::nullopt;
  double lo = 0.0, hi = acc_sat;
  for (int it = 0; it < 200 && hi - lo > 1e-15; ++it) {
    const double mid = 0.5 * (lo + hi);
    (excess(mid) > 0.0 ? hi : lo) = mid;
  }
  return hi;
}

// -(j/w) ln(1 - w^3 c / j): where (j/w^3)(1 - e^{-w a/j}) reaches c; empty beyond its supremum.
std::optional<double> log_limit(double j, double omega, double c, double T_c) {
  const double r = omega * omega * omega * c / j;
  if (r < 0.0) return 0.0;
  if (r >= -std::expm1(-omega * T_c)) return std::nullopt;
  return -(j / omega) * std::log1p(-r);
}

}  // namespace

FeasibilityReport<double> initial_tick_feasibility(const SimConfig& base, Axis axis, TailMode tail, double acc) {
  return tick0_sums(base, axis, tail, acc).report;
}

InitialLimit initial_amplitude_limit(const SimConfig& base, Axis axis, TailMode tail) {
  InitialLimit r;
  r.axis = axis;
  r.tail = tail;
  r.j_max = base.bounds(axis).j_max;
  r.j_min = base.bounds(axis).j_min;
  const Tick0Sums s = tick0_sums(base, axis, tail, 0.0);
  r.omega = s.omega;
  r.xi0 = 0.0;  // COM at rest at the origin of S (contract section 5)
  r.L = s.L;
  r.H = s.H;
  r.W = s.W;
  r.c_upper = r.xi0 - r.L;
  r.c_lower = r.H - r.xi0;
  r.c_width = r.W;
  r.feasible_at_zero = s.report.feasible;
  // Beyond max|j| T_c neither ramp reaches its cap within the horizon: b stops changing.
  const double acc_sat = std::max(r.j_max, -r.j_min) * base.T_c;
  const auto b = [&](double acc) { return tick0_b(base, axis, tail, r.omega, acc); };
  const std::optional<double> lim[3] = {
      first_excess([&](double a) { return b(a).first - r.c_upper; }, acc_sat),
      first_excess([&](double a) { return -b(a).second - r.c_lower; }, acc_sat),
      first_excess([&](double a) { return b(a).first - b(a).second - r.c_width; }, acc_sat)};
  const char* names[3] = {"upper", "lower", "width"};
  for (int i = 0; i < 3; ++i)
    if (lim[i] && (!r.limit || *lim[i] < *r.limit)) {
      r.limit = lim[i];
      r.binding = names[i];
    }
  if (tail == TailMode::Hold && r.j_min == -r.j_max) {
    const double j = r.j_max;
    const std::optional<double> f[3] = {log_limit(j, r.omega, r.c_upper, base.T_c),
                                        log_limit(j, r.omega, r.c_lower, base.T_c),
                                        log_limit(j, r.omega, 0.5 * r.c_width, base.T_c)};
    for (const auto& v : f)
      if (v && (!r.formula_limit || *v < *r.formula_limit)) r.formula_limit = v;
  }
  return r;
}

void write_initial_limit_csv(const std::string& path, const std::vector<InitialLimit>& limits) {
  std::ostringstream f;
  f << "axis,tail,controller,limit,formula_limit,binding,L,H,W,omega,j_min,j_max\n";
  char buf[512];
  for (const auto& l : limits) {
    std::snprintf(buf, sizeof buf, "%s,%s,%s,%s,%s,%s,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", axis_name(l.axis),
                  to_string(l.tail), to_string(ControllerKind::Contingency), l.limit ? fmt_value(*l.limit).c_str() : "",
                  l.formula_limit ? fmt_value(*l.formula_limit).c_str() : "", l.binding, l.L, l.H, l.W, l.omega,
                  l.j_min, l.j_max);
    f << buf;
  }
  cmpc::tools::write_file_atomically(path, f.str());
}

}  // namespace cmpc::sim
