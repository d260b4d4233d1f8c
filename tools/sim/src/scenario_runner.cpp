#include "cmpc_sim/scenario_runner.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <stdexcept>

#include "cmpc_sim/qp_dump.hpp"

namespace cmpc::sim {

namespace {

// fopen-based writer: %.17g through snprintf is the fastest exact text for doubles here.
struct File {
  std::FILE* f = nullptr;
  std::string path;
  explicit File(const std::string& p) : f(std::fopen(p.c_str(), "w")), path(p) {
    if (!f) throw std::runtime_error("cannot write " + p);
  }
  ~File() {
    if (f) std::fclose(f);
  }
  void close() {
    const bool bad = std::ferror(f) != 0;
    const bool close_failed = std::fclose(f) != 0;
    f = nullptr;
    if (bad || close_failed) throw std::runtime_error("error writing " + path);
  }
  File(const File&) = delete;
  File& operator=(const File&) = delete;
};

std::string plan_time_label(double t) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", t);
  return buf;
}

}  // namespace

std::vector<ControllerId> selected_controllers(const SimConfig& c) {
  switch (c.controller) {
    case ControllerChoice::C1: return {ControllerId::C1};
    case ControllerChoice::C2: return {ControllerId::C2};
    case ControllerChoice::Both: break;
  }
  return {ControllerId::C1, ControllerId::C2};
}

std::vector<Axis> moving_axes(const SimConfig& c) {
  if (c.scenario.kind == ScenarioKind::Margin) return {c.scenario.margin.axis};
  return {Axis::X, Axis::Y};
}

void write_trace_csv(const std::string& path, const AxisRunResult& r) {
  File f(path);
  std::fputs("t,axis,controller,zmp,com,com_vel,dcm,surface_acc,feasible,iterations,solve_us,"
             "fallback,closed_form_feasible,status,feasibility_margin,b_u,b_l,region_lo,region_hi,kkt,"
             "bound_violation,outcome\n",
             f.f);
  const char* axis = axis_name(r.axis);
  const char* ctrl = to_string(r.controller);
  for (const TickRecord& t : r.ticks) {
    std::fprintf(f.f, "%.17g,%s,%s,%.17g,%.17g,%.17g,%.17g,%.17g,%d,%d,%.17g,%d,%d,%s,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%d,%s\n",
                 t.t, axis, ctrl, t.zmp, t.com, t.com_vel, t.dcm, t.surface_acc, t.feasible ? 1 : 0, t.iterations,
                 t.solve_us, t.fallback ? 1 : 0, t.closed_form_feasible ? 1 : 0, to_string(t.status),
                 t.feasibility_margin, t.b_u, t.b_l, t.region_lo, t.region_hi, t.kkt, t.bound_violation ? 1 : 0, to_string(t.outcome));
  }
  f.close();
}

void write_plan_csv(const std::string& path, const AxisRunResult& r, const PlanSnapshot& p, double dt) {
  File f(path);
  const bool c1 = r.controller == ControllerId::C1;
  std::fputs(c1 ? "k,t_k,i,t,feasible,U_u,U_l,region_lo,region_hi\n" : "k,t_k,i,t,feasible,U,region_lo,region_hi\n", f.f);
  for (std::size_t i = 0; i < p.upper.size(); ++i) {
    const double t = static_cast<double>(p.k + static_cast<std::int64_t>(i)) * dt;
    if (c1)
      std::fprintf(f.f, "%lld,%.17g,%zu,%.17g,%d,%.17g,%.17g,%.17g,%.17g\n", static_cast<long long>(p.k), p.t_k, i, t,
                   p.feasible ? 1 : 0, p.upper[i], p.lower[i], p.region_lo[i], p.region_hi[i]);
    else
      std::fprintf(f.f, "%lld,%.17g,%zu,%.17g,%d,%.17g,%.17g,%.17g\n", static_cast<long long>(p.k), p.t_k, i, t,
                   p.feasible ? 1 : 0, p.upper[i], p.region_lo[i], p.region_hi[i]);
  }
  f.close();
}

ScenarioRunResult run_scenario(const SimConfig& c, const ScenarioRunOptions& opt, const std::string& out_dir) {
  std::filesystem::create_directories(out_dir);
  ScenarioRunResult res;
  res.scenario = to_string(c.scenario.kind);
  std::unique_ptr<QpDumpWriter> dump;
  if (!opt.dump_qp_path.empty()) dump = std::make_unique<QpDumpWriter>(opt.dump_qp_path);
  for (ControllerId ctrl : selected_controllers(c)) {
    ControllerOutcome outcome;
    outcome.controller = ctrl;
    for (Axis axis : moving_axes(c)) {
      AxisRunOptions ao;
      ao.stop_at_failure = opt.stop_at_failure;
      ao.timing = opt.timing;
      ao.plan_at = opt.plan_at;
      if (dump) ao.qp_sink = [&dump](const QpRecord& q) { dump->write(q); };
      AxisRunResult r = run_axis(c, ctrl, axis, ao);
      const std::string stem = res.scenario + "_" + to_string(ctrl) + "_" + axis_name(axis);
      write_trace_csv(out_dir + "/" + stem + ".csv", r);
      res.files.push_back(stem + ".csv");
      for (const PlanSnapshot& p : r.plans) {
        const std::string name = stem + "_plan_" + plan_time_label(p.t_k) + ".csv";
        write_plan_csv(out_dir + "/" + name, r, p, c.dt());
        res.files.push_back(name);
      }
      if (r.failed) {
        if (!outcome.failed || r.fail_time < outcome.fail_time) {
          outcome.failed = true;
          outcome.fail_time = r.fail_time;
          outcome.fail_axes = {axis};
        } else if (r.fail_time == outcome.fail_time) {
          outcome.fail_axes.push_back(axis);
        }
      }
      res.runs.push_back(std::move(r));
    }
    res.outcomes.push_back(outcome);
  }
  if (dump) dump->close();
  return res;
}

std::string summary_line(const ScenarioRunResult& r, const ControllerOutcome& o) {
  std::string s = std::string(to_string(o.controller)) + " on " + r.scenario + ": ";
  if (!o.failed) return s + "survived";
  char buf[64];
  std::snprintf(buf, sizeof buf, "failed at t = %.2f s", o.fail_time);
  s += buf;
  s += o.fail_axes.size() > 1 ? " on axes " : " on axis ";
  for (std::size_t i = 0; i < o.fail_axes.size(); ++i) s += (i ? " and " : "") + std::string(axis_name(o.fail_axes[i]));
  return s;
}

}  // namespace cmpc::sim
