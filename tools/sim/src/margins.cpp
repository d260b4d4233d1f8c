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
#include "cmpc/start_certificate.hpp"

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
FeasibilityReport<double> tick0_qp(const SimConfig& c, Axis axis, TailMode tail, double acc) {
  auto mpc = std::make_unique<ContingencyMpc<double, N, n>>();
  auto qp = std::make_unique<CondensedQp<double, N>>();
  const Status s = mpc->configure(start_params(c, axis, tail, acc), c.gait, axis);
  if (s != Status::Ok) throw std::runtime_error(std::string("core refused the configuration: ") + to_string(s));
  TickTerms<double> terms;
  const Status a = mpc->assemble(0, AxisMeasurement<double>{}, mpc->initial_zmp(), *qp, terms);
  if (a != Status::Ok) throw std::runtime_error(std::string("tick-0 assembly failed: ") + to_string(a));
  return terms.feasibility;
}

}  // namespace

AxisControllerParams<double> start_params(const SimConfig& c, Axis axis, TailMode tail, double acc) {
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
  return p;
}

FeasibilityReport<double> initial_tick_feasibility(const SimConfig& base, Axis axis, TailMode tail, double acc) {
  FeasibilityReport<double> r;
  const bool ok = cmpc::tools::dispatch_horizon(base.N, [&](auto N) {
    if (!cmpc::tools::dispatch_coupled(base.n, [&](auto n) {
          r = tick0_qp<decltype(N)::value, decltype(n)::value>(base, axis, tail, acc);
        }))
      throw std::runtime_error("unsupported contingency length n = " + std::to_string(base.n));
  });
  if (!ok) throw std::runtime_error("unsupported horizon N = " + std::to_string(base.N));
  return r;
}

InitialLimit initial_amplitude_limit(const SimConfig& base, Axis axis, TailMode tail) {
  // Core's start certificate (cmpc/start_certificate.hpp, contract section 11): the amplitude part.
  Tick0Support<double> sp;
  BoundLimit<double> lim;
  Status st = Status::Ok;
  const bool ok = cmpc::tools::dispatch_horizon(base.N, [&](auto N) {
    st = certify_amplitude<double, decltype(N)::value>(start_params(base, axis, tail, 0.0), base.gait, axis, base.n,
                                                        StartState<double>{}, sp, lim);
  });
  if (!ok) throw std::runtime_error("unsupported horizon N = " + std::to_string(base.N));
  if (st != Status::Ok) throw std::runtime_error(std::string("core refused the configuration: ") + to_string(st));
  InitialLimit r;
  r.axis = axis;
  r.tail = tail;
  r.j_max = base.bounds(axis).j_max;
  r.j_min = base.bounds(axis).j_min;
  r.omega = sp.omega;
  r.xi0 = sp.xi;  // COM at rest at the origin of S (contract section 5)
  r.L = sp.L;
  r.H = sp.H;
  r.W = sp.W;
  r.c_upper = sp.c_upper();
  r.c_lower = sp.c_lower();
  r.c_width = sp.c_width();
  r.feasible_at_zero = lim.kind != LimitKind::None;
  if (lim.kind == LimitKind::Limited) r.limit = lim.value;
  if (lim.kind == LimitKind::None) r.limit = 0.0;
  if (lim.kind != LimitKind::Unlimited) r.binding = to_string(lim.binding);
  if (lim.has_closed_form) r.formula_limit = lim.closed_form;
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
