// cmpc-physics: the firmware loop in lock-step with a MuJoCo plant node (tools/physics).
//   cmpc-physics run --config FILE [--set k=v]... --out DIR [--force]
//   cmpc-physics margins ... (physics_study.hpp)
// Exit codes: 0 done (a fall is a result), 1 run-time error (I/O, MuJoCo refused the model),
// 2 usage or configuration error (one line naming the option or key), 3 --out in use by another run.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "cmpc_tools/interrupt.hpp"
#include "cmpc_physics/physics_run.hpp"
#include "cmpc_physics/physics_study.hpp"
#include "cmpc_tools/output_dir.hpp"

namespace {

using cmpc::tools::OutputDirClaim;
using cmpc::tools::OutputDirError;

struct Common {
  std::string config, out;
  std::vector<std::string> sets;
  bool force = false;
};

void add_common(CLI::App* app, Common& o) {
  app->add_option("--config", o.config, "simulator TOML file (default: the built-in paper config)");
  app->add_option("--set", o.sets, "section.key=value (also firmware.*, plant.*, physics.*; see --help-config)");
  app->add_option("--out", o.out, "output directory")->required();
  app->add_flag("--force", o.force, "replace the files of a previous run in --out");
}

void print_run(const cmpc::physics::PhysicsRunResult& r) {
  const char* id = cmpc::sim::to_string(r.controller);
  std::printf("%s: %lld of %lld ticks; contract: %s; physics: %s\n", id, static_cast<long long>(r.ticks_run),
              static_cast<long long>(r.ticks_planned),
              r.contract_failed() ? ("first infeasible tick at t = " + std::to_string(r.contract_fail_time()) + " s").c_str()
                                  : "feasible at every tick",
              r.physical.failed() ? (std::string(cmpc::physics::to_string(r.physical.kind)) + " at t = " +
                                     std::to_string(r.physical.time) + " s (" + r.physical.detail + ")")
                                        .c_str()
                                  : "upright, no physical failure");
  std::printf("%s: COP - realised ZMP max %.2f mm (rms %.2f), LIP-implied ZMP - COP max %.2f mm; max foot tilt %.4f rad, "
              "slip %.2f mm; MuJoCo warnings %llu\n",
              id, 1e3 * r.stats.max_cop_error,
              r.stats.cop_samples ? 1e3 * std::sqrt(r.stats.sum_sq_cop_error / static_cast<double>(r.stats.cop_samples)) : 0.0,
              1e3 * r.stats.max_lip_gap, r.stats.max_tilt, 1e3 * r.stats.max_slip,
              static_cast<unsigned long long>(r.stats.warnings));
}

}  // namespace

int main(int argc, char** argv) {
  // SIGINT/SIGTERM: the temporary being written is removed, then the default action (complete or absent).
  cmpc::tools::install_interrupt_handlers(cmpc::tools::InterruptMode::Exit);
  CLI::App app{"cmpc-physics: the firmware loop balancing a MuJoCo robot on a moving deck"};
  app.require_subcommand(0, 1);
  bool help_config = false;
  app.add_flag("--help-config", help_config, "list the firmware.*, plant.* and physics.* keys");
  Common run_o, margins_o;
  CLI::App* run = app.add_subcommand("run", "one run of the configured controller (controller.kind; both: C1 then C2)");
  add_common(run, run_o);
  CLI::App* margins = app.add_subcommand("margins", "Table II margin searches with both failure criteria, and the LIP's");
  add_common(margins, margins_o);
  std::string scale = "ci";
  margins->add_option("--scale", scale, "ci (a coarse grid, CI-sized) or full (the LIP study's grid)");
  std::string kinds = "both";
  margins->add_option("--kinds", kinds, "amplitude, frequency or both");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    std::fprintf(stderr, "cmpc-physics: usage error: %s (see cmpc-physics --help)\n", e.what());
    return 2;
  }
  if (help_config) {
    std::cout << cmpc::sil::host_keys_help() << cmpc::physics::physics_keys_help();
    return 0;
  }
  const Common& o = *run ? run_o : margins_o;
  if (!*run && !*margins) {
    std::fprintf(stderr, "cmpc-physics: usage error: a subcommand is required: run or margins\n");
    return 2;
  }
  if (*margins && scale != "ci" && scale != "full") {
    std::fprintf(stderr, "cmpc-physics: usage error: --scale must be ci or full, got '%s'\n", scale.c_str());
    return 2;
  }
  if (*margins && kinds != "both" && kinds != "amplitude" && kinds != "frequency") {
    std::fprintf(stderr, "cmpc-physics: usage error: --kinds must be amplitude, frequency or both, got '%s'\n",
                 kinds.c_str());
    return 2;
  }
  cmpc::physics::PhysicsConfig c;
  try {
    c = cmpc::physics::load_physics_config(o.config, o.sets);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cmpc-physics: %s\n", e.what());
    return 2;
  }
  try {
    OutputDirClaim dir(o.out, o.force, {"*.csv", "*.md", "*.txt", "bus.log", "c1", "c2"});
    if (*run) {
      std::vector<cmpc::sim::ControllerKind> ids;
      if (c.host.sim.controller != cmpc::sim::ControllerChoice::C2) ids.push_back(cmpc::sim::ControllerKind::Contingency);
      if (c.host.sim.controller != cmpc::sim::ControllerChoice::C1) ids.push_back(cmpc::sim::ControllerKind::Regular);
      for (auto id : ids) {
        cmpc::physics::PhysicsRunOptions ro;
        const std::string sub = cmpc::sim::to_string(id);
        ro.out_dir = dir.path(sub);
        const auto r = cmpc::physics::run_physics(c, id, ro);
        for (const auto& f : r.files) dir.record(sub + "/" + f);
        print_run(r);
      }
    } else {
      const auto which = kinds == "amplitude"   ? cmpc::physics::MarginKinds::Amplitude
                         : kinds == "frequency" ? cmpc::physics::MarginKinds::Frequency
                                                : cmpc::physics::MarginKinds::Both;
      const auto rows = cmpc::physics::run_physics_margins(c, scale == "full", stderr, which);
      cmpc::physics::write_physics_margins_csv(dir.path("margins.csv"), rows);
      dir.record("margins.csv");
      cmpc::tools::write_file_atomically(dir.path("margins.md"), cmpc::physics::physics_margins_markdown(rows));
      dir.record("margins.md");
      std::cout << cmpc::physics::physics_margins_markdown(rows);
    }
    dir.write_manifest();
  } catch (const OutputDirError& e) {
    std::fprintf(stderr, "cmpc-physics: %s\n", e.what());
    return e.kind() == OutputDirError::Kind::Busy ? 3 : (e.kind() == OutputDirError::Kind::NotEmpty ? 2 : 1);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cmpc-physics: %s\n", e.what());
    return 1;
  }
  return 0;
}
