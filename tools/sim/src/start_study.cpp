#include "cmpc_sim/start_study.hpp"

#include <chrono>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "cmpc_tools/atomic_output.hpp"
#include "cmpc_tools/horizons.hpp"

namespace cmpc::sim {

const AxisRunResult* CertifiedScenario::find(ControllerKind ctrl, Axis axis) const {
  for (const auto& r : runs)
    if (r.controller == ctrl && r.axis == axis) return &r;
  return nullptr;
}

CertifiedStudy run_certified_study(const SimConfig& base, int workers) {
  const auto t0 = std::chrono::steady_clock::now();
  SimConfig c = base;
  c.start.policy = StartPolicy::Wait;
  CertifiedStudy out;
  out.max_wait = c.start.max_wait;
  std::vector<MarginJob> jobs;
  for (TailMode tail : {TailMode::Hold, TailMode::Truncated})
    for (MarginKind kind : {MarginKind::Amplitude, MarginKind::Frequency})
      for (Axis axis : {Axis::X, Axis::Y})
        for (ControllerKind ctrl : {ControllerKind::Contingency, ControllerKind::Regular})
          jobs.push_back(MarginJob{"paper", c.margins.paper_steps, tail, kind, axis, ctrl});
  out.margins.resize(jobs.size());
  parallel_for(static_cast<int>(jobs.size()), workers, [&](int i) {
    out.margins[static_cast<std::size_t>(i)] = run_margin_job(c, jobs[static_cast<std::size_t>(i)]);
  });
  for (TailMode tail : {TailMode::Hold, TailMode::Truncated})
    for (ScenarioKind kind : {ScenarioKind::Sine, ScenarioKind::Random}) {
      CertifiedScenario sc;
      sc.tail = tail;
      sc.kind = kind;
      SimConfig s = c;
      s.tail = tail;
      s.scenario.kind = kind;
      sc.decision = decide_start(s);
      sc.walked = started_config(s, sc.decision);
      AxisRunOptions opt;
      opt.record_ticks = false;
      opt.timing = false;
      for (ControllerKind ctrl : {ControllerKind::Contingency, ControllerKind::Regular})
        for (Axis axis : {Axis::X, Axis::Y}) sc.runs.push_back(run_axis(s, ctrl, axis, opt));
      out.scenarios.push_back(std::move(sc));
    }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

namespace {

StartCurvePoint curve_point(const SimConfig& base, const char* sweep, Axis axis, TailMode tail, double T_init,
                            double xi0) {
  SimConfig c = base;
  c.gait.T_init = T_init;
  StartCurvePoint p;
  p.sweep = sweep;
  p.axis = axis;
  p.tail = tail;
  p.T_init = T_init;
  p.xi0 = xi0;
  StartState<double> s;
  s.com = xi0;  // at rest: the DCM is the COM
  Tick0Support<double> sp;
  BoundLimit<double> lim;
  Status st = Status::Ok;
  if (!cmpc::tools::dispatch_horizon(c.N, [&](auto N) {
        st = certify_amplitude<double, decltype(N)::value>(start_params(c, axis, tail, 0.0), c.gait, axis, c.n, s, sp,
                                                            lim);
      }))
    throw std::runtime_error("unsupported horizon N = " + std::to_string(c.N));
  if (st != Status::Ok) throw std::runtime_error(std::string("core refused the configuration: ") + to_string(st));
  p.kind = lim.kind;
  p.limit = lim.value;
  p.binding = lim.binding;
  return p;
}

}  // namespace

std::vector<StartCurvePoint> start_certificate_curves(const SimConfig& base) {
  std::vector<StartCurvePoint> pts;
  for (Axis axis : {Axis::X, Axis::Y})
    for (TailMode tail : {TailMode::Hold, TailMode::Truncated}) {
      for (int i = 0; i <= 100; ++i) pts.push_back(curve_point(base, "T_init", axis, tail, 0.01 * i, 0.0));
      const double half = axis == Axis::X ? base.gait.d_x / 2 : (base.gait.s_y + base.gait.d_y) / 2;
      for (int i = 0; i <= 80; ++i)
        pts.push_back(curve_point(base, "xi0", axis, tail, base.gait.T_init, -half + 2.0 * half * i / 80.0));
    }
  return pts;
}

void write_start_certificate_csv(const std::string& path, const std::vector<StartCurvePoint>& points) {
  std::ostringstream f;
  f << "sweep,axis,tail,T_init,xi0,kind,limit,binding\n";
  char buf[256];
  for (const auto& p : points) {
    std::snprintf(buf, sizeof buf, "%s,%s,%s,%.17g,%.17g,%s,", p.sweep.c_str(), axis_name(p.axis), to_string(p.tail),
                  p.T_init, p.xi0, to_string(p.kind));
    f << buf;
    if (p.kind == LimitKind::Limited) {
      std::snprintf(buf, sizeof buf, "%.17g", p.limit);
      f << buf;
    }
    f << ',' << (p.kind == LimitKind::Unlimited ? "" : to_string(p.binding)) << '\n';
  }
  cmpc::tools::write_file_atomically(path, f.str());
}

}  // namespace cmpc::sim
