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
#include <thread>

#include "cmpc_tools/atomic_output.hpp"

namespace cmpc::sim {

namespace {
constexpr double kTwoPi = 6.283185307179586476925286766559;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Shows "label: done/total ..." on one line of a terminal (or a line per 10 % elsewhere).
class Progress {
 public:
  Progress(std::FILE* out, const char* label, int total)
      : out_(out), label_(label), total_(total), tty_(out && isatty(fileno(out))), t0_(Clock::now()) {}
  void advance(int runs) {
    const int done = ++done_;
    runs_ += runs;
    if (!out_) return;
    std::lock_guard<std::mutex> lock(mutex_);
    const int decile = total_ > 0 ? done * 10 / total_ : 10;
    if (!tty_ && decile == last_decile_ && done != total_) return;
    last_decile_ = decile;
    std::fprintf(out_, "%s%s: %d/%d done, %ld runs, %.1f s%s", tty_ ? "\r" : "", label_, done, total_,
                 static_cast<long>(runs_.load()), seconds_since(t0_), tty_ ? "   " : "\n");
    if (tty_ && done == total_) std::fputc('\n', out_);
    std::fflush(out_);
  }

 private:
  std::FILE* out_;
  const char* label_;
  int total_;
  bool tty_;
  Clock::time_point t0_;
  std::atomic<int> done_{0};
  std::atomic<long> runs_{0};
  int last_decile_ = -1;
  std::mutex mutex_;
};

std::string fmt_value(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}
}  // namespace

double MarginGrid::value(int i) const {
  const double v = start + static_cast<double>(i) * step;
  return std::round(v * 1e12) / 1e12;
}

MarginGrid MarginGrid::from_range(double start, double step, double max) {
  MarginGrid g;
  g.start = start;
  g.step = step;
  g.count = static_cast<int>(std::floor((max - start) / step + 1e-9)) + 1;
  if (g.count < 0) g.count = 0;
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

RunOutcome run_margin_case(const SimConfig& cfg, ControllerId controller, Axis axis) {
  AxisRunOptions opt;
  opt.record_ticks = false;
  opt.stop_at_failure = true;
  opt.timing = false;
  const AxisRunResult r = run_axis(cfg, controller, axis, opt);
  return RunOutcome{!r.failed, r.fail_time, r.solver_disagreements};
}

std::vector<MarginJobResult> run_margin_sweep(const SimConfig& base, int workers, std::FILE* progress) {
  std::vector<MarginJob> jobs;
  const std::pair<const char*, int> protocols[] = {{"paper", base.margins.paper_steps},
                                                   {"sustained", base.margins.sustained_steps}};
  for (const auto& [protocol, steps] : protocols)
    for (TailMode tail : {TailMode::Hold, TailMode::Truncated})
      for (MarginKind kind : {MarginKind::Amplitude, MarginKind::Frequency})
        for (Axis axis : {Axis::X, Axis::Y})
          for (ControllerId ctrl : {ControllerId::C1, ControllerId::C2})
            jobs.push_back(MarginJob{protocol, steps, tail, kind, axis, ctrl});

  const MarginsConfig& m = base.margins;
  std::vector<MarginJobResult> results(jobs.size());
  Progress bar(progress, "margins", static_cast<int>(jobs.size()));
  parallel_for(static_cast<int>(jobs.size()), workers, [&](int i) {
    const auto t0 = Clock::now();
    const MarginJob& job = jobs[static_cast<std::size_t>(i)];
    MarginJobResult& out = results[static_cast<std::size_t>(i)];
    out.job = job;
    if (job.kind == MarginKind::Amplitude) {
      out.grid = MarginGrid::from_range(m.amplitude_start, m.amplitude_step, m.amplitude_max);
      const double w = kTwoPi * m.amplitude_f;
      out.result = search_margin(out.grid, [&](double acc) {
        return run_margin_case(margin_run_config(base, job.steps, job.tail, job.axis, acc / (w * w), m.amplitude_f),
                               job.controller, job.axis);
      });
    } else {
      out.grid = MarginGrid::from_range(m.frequency_start, m.frequency_step, m.frequency_max);
      out.result = search_margin(out.grid, [&](double f) {
        return run_margin_case(margin_run_config(base, job.steps, job.tail, job.axis, m.frequency_A, f),
                               job.controller, job.axis);
      });
    }
    out.seconds = seconds_since(t0);
    bar.advance(out.result.runs);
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
                                   MarginKind kind, Axis axis, ControllerId ctrl) {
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
      const MarginJobResult* any = find_result(results, protocol, tail, MarginKind::Amplitude, Axis::X, ControllerId::C1);
      if (!any) continue;
      out << "\n**Protocol " << protocol << " (steps = " << any->job.steps << "), tail "
          << (tail == TailMode::Hold ? "hold" : "truncated") << "**\n\n";
      out << "| margin | x: C1 | x: C2 | y: C1 | y: C2 |\n|---|---|---|---|---|\n";
      for (MarginKind kind : {MarginKind::Amplitude, MarginKind::Frequency}) {
        if (kind == MarginKind::Amplitude)
          out << "| Amplitude (f_s = " << fmt_value(m.amplitude_f) << " Hz) (m/s^2) |";
        else
          out << "| Frequency (A = " << fmt_value(m.frequency_A * 100.0) << " cm) (Hz) |";
        for (Axis axis : {Axis::X, Axis::Y})
          for (ControllerId c : {ControllerId::C1, ControllerId::C2}) {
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
  cmpc::tools::AtomicFile out(path);  // complete or absent
  std::ostream& f = out.stream();
  f << "protocol,tail,kind,axis,controller,margin,first_fail,first_fail_time\n";
  for (const auto& r : results) {
    const auto& s = r.result;
    f << r.job.protocol << ',' << (r.job.tail == TailMode::Hold ? "hold" : "truncated") << ',' << to_string(r.job.kind)
      << ',' << axis_name(r.job.axis) << ',' << to_string(r.job.controller) << ','
      << (s.margin ? fmt_value(*s.margin) : "") << ',' << (s.first_fail ? fmt_value(*s.first_fail) : "") << ','
      << (s.first_fail ? fmt_value(s.first_fail_time) : "") << '\n';
  }
  out.commit();
}

std::vector<MapCell> run_margin_map(const SimConfig& base, int workers, std::FILE* progress) {
  const MapConfig& m = base.map;
  std::vector<MapCell> cells;
  for (TailMode tail : {TailMode::Hold, TailMode::Truncated})
    for (Axis axis : {Axis::X, Axis::Y})
      for (ControllerId ctrl : {ControllerId::C1, ControllerId::C2})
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
  cmpc::tools::AtomicFile out(path);  // complete or absent
  std::ostream& f = out.stream();
  f << "tail,axis,controller,f,acc_amplitude,A,passed,fail_time\n";
  char buf[256];
  for (const auto& c : cells) {
    std::snprintf(buf, sizeof buf, "%s,%s,%s,%.17g,%.17g,%.17g,%d,", c.tail == TailMode::Hold ? "hold" : "truncated",
                  axis_name(c.axis), to_string(c.controller), c.f, c.acc, c.A, c.passed ? 1 : 0);
    f << buf;
    if (!c.passed) {
      std::snprintf(buf, sizeof buf, "%.17g", c.fail_time);
      f << buf;
    }
    f << '\n';
  }
  out.commit();
}

}  // namespace cmpc::sim
