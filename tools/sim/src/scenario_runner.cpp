#include "cmpc_sim/scenario_runner.hpp"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "cmpc_sim/qp_dump.hpp"
#include "cmpc_tools/atomic_output.hpp"

namespace cmpc::sim {

namespace {

std::string plan_time_label(double t) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", t);
  return buf;
}

}  // namespace

std::vector<ControllerKind> selected_controllers(const SimConfig& c) {
  switch (c.controller) {
    case ControllerChoice::C1: return {ControllerKind::Contingency};
    case ControllerChoice::C2: return {ControllerKind::Regular};
    case ControllerChoice::Both: break;
  }
  return {ControllerKind::Contingency, ControllerKind::Regular};
}

std::vector<Axis> moving_axes(const SimConfig& c) {
  if (c.scenario.kind == ScenarioKind::Margin) return {c.scenario.margin.axis};
  return {Axis::X, Axis::Y};
}

// Complete or absent: written to a temporary beside `path`, renamed after a checked close.
void write_trace_csv(const std::string& path, const AxisRunResult& r) {
  cmpc::tools::AtomicFile f(path);
  f.write("t,axis,controller,zmp,com,com_vel,dcm,surface_acc,feasible,iterations,solve_us,"
             "fallback,closed_form_feasible,status,feasibility_margin,b_u,b_l,region_lo,region_hi,kkt,"
             "bound_violation,outcome\n");
  const char* axis = axis_name(r.axis);
  const char* ctrl = to_string(r.controller);
  for (const TickRecord& t : r.ticks) {
    f.printf("%.17g,%s,%s,%.17g,%.17g,%.17g,%.17g,%.17g,%d,%d,%.17g,%d,%d,%s,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%d,%s\n",
                 t.t, axis, ctrl, t.zmp, t.com, t.com_vel, t.dcm, t.surface_acc, t.feasible ? 1 : 0, t.iterations,
                 t.solve_us, t.fallback ? 1 : 0, t.closed_form_feasible ? 1 : 0, to_string(t.status),
                 t.feasibility_margin, t.b_u, t.b_l, t.region_lo, t.region_hi, t.kkt, t.bound_violation ? 1 : 0, to_string(t.outcome));
  }
  f.commit();
}

void write_plan_csv(const std::string& path, const AxisRunResult& r, const PlanSnapshot& p, double dt) {
  cmpc::tools::AtomicFile f(path);
  const bool c1 = r.controller == ControllerKind::Contingency;
  f.write(c1 ? "k,t_k,i,t,feasible,U_u,U_l,region_lo,region_hi\n" : "k,t_k,i,t,feasible,U,region_lo,region_hi\n");
  for (std::size_t i = 0; i < p.upper.size(); ++i) {
    const double t = static_cast<double>(p.k + static_cast<std::int64_t>(i)) * dt;
    if (c1)
      f.printf("%lld,%.17g,%zu,%.17g,%d,%.17g,%.17g,%.17g,%.17g\n", static_cast<long long>(p.k), p.t_k, i, t,
                   p.feasible ? 1 : 0, p.upper[i], p.lower[i], p.region_lo[i], p.region_hi[i]);
    else
      f.printf("%lld,%.17g,%zu,%.17g,%d,%.17g,%.17g,%.17g\n", static_cast<long long>(p.k), p.t_k, i, t,
                   p.feasible ? 1 : 0, p.upper[i], p.region_lo[i], p.region_hi[i]);
  }
  f.commit();
}

ScenarioRunResult run_scenario(const SimConfig& c, const ScenarioRunOptions& opt, const std::string& out_dir) {
  std::filesystem::create_directories(out_dir);
  ScenarioRunResult res;
  res.scenario = to_string(c.scenario.kind);
  std::unique_ptr<QpDumpWriter> dump;
  if (!opt.dump_qp_path.empty()) dump = std::make_unique<QpDumpWriter>(opt.dump_qp_path);
  for (ControllerKind ctrl : selected_controllers(c)) {
    ControllerOutcome outcome;
    outcome.controller = ctrl;
    for (Axis axis : moving_axes(c)) {
      AxisRunOptions ao;
      ao.stop_at_failure = opt.stop_at_failure;
      ao.timing = opt.timing;
      ao.plan_at = opt.plan_at;
      if (dump) ao.qp_sink = [&dump](const QpRecord& q) { dump->write(q); };
      const auto t0 = std::chrono::steady_clock::now();
      AxisRunResult r = run_axis(c, ctrl, axis, ao);
      if (opt.progress)
        std::fprintf(opt.progress, "run: %s %s: %lld ticks in %.1f s\n", to_string(ctrl), axis_name(axis),
                     static_cast<long long>(r.ticks_run),
                     std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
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
