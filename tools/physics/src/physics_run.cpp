#include "cmpc_physics/physics_run.hpp"

#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>

#include "cmpc_fw/loop_dispatch.hpp"
#include "cmpc_hal/fake_clock.hpp"
#include "cmpc_hal/memory_bus.hpp"
#include "cmpc_physics/physics_node.hpp"
#include "cmpc_sil/bus_recorder.hpp"
#include "cmpc_sil/sil_run.hpp"
#include "cmpc_sim/scenario_runner.hpp"
#include "cmpc_tools/atomic_output.hpp"

namespace cmpc::physics {

namespace {

template <typename Controller>
PhysicsRunResult run_with(const PhysicsConfig& c, sim::ControllerKind id, const PhysicsRunOptions& o) {
  hal::FakeClock clock(0);
  auto bus = std::make_unique<hal::MemoryBus>(clock, 3, hal::FaultConfig{});
  hal::MemoryBusNode& fw_node = bus->node(0);
  hal::MemoryBusNode& plant_bus = bus->node(1);
  hal::MemoryBusNode& logger = bus->node(2);
  auto loop = std::make_unique<fw::ControlLoop<Controller>>(fw_node, clock, clock);
  const fw::LoopStatus ls = loop->configure(c.host.loop);
  if (ls != fw::LoopStatus::Ok) throw std::runtime_error(std::string("firmware refused the configuration: ") + fw::to_string(ls));
  LeggedPlant plant(c, o.record);
  PhysicsNode node(c, plant_bus, plant);
  loop->start_at(0);

  sil::BusRecorder recorder(logger, o.out_dir);  // the bus as DIR/bus.log
  auto drain_logger = [&] { recorder.drain(); };

  PhysicsRunResult res;
  res.controller = id;
  const double dt = c.host.sim.dt();
  const std::int64_t period = loop->period_ns();
  res.ticks_planned = static_cast<std::int64_t>(std::llround(c.host.sim.run_duration() / dt));
  for (int a = 0; a < 2; ++a) {
    sim::AxisRunResult r;
    r.controller = id;
    r.axis = a == 0 ? Axis::X : Axis::Y;
    r.bounds = c.host.loop.axis[a].bounds;
    if (o.record) r.ticks.reserve(static_cast<std::size_t>(res.ticks_planned));
    res.runs.push_back(std::move(r));
  }
  for (std::int64_t k = 0; k < res.ticks_planned && !plant.stopped(); ++k) {
    clock.set(k * period);
    const double t = static_cast<double>(k) * dt;
    node.publish(k);
    drain_logger();
    loop->wait_release();
    loop->run_released();
    const fw::TickReport& rep = loop->complete();
    drain_logger();
    node.consume(clock.now_ns());
    res.flags_seen = static_cast<std::uint16_t>(res.flags_seen | rep.flags);
    bool contract_failed = false;
    for (int a = 0; a < 2; ++a) {
      sim::AxisRunResult& r = res.runs[static_cast<std::size_t>(a)];
      sim::TickRecord tr;
      tr.t = t;
      tr.zmp = node.applied_zmp(a);
      tr.com = node.published_com(a);
      tr.com_vel = node.published_com_vel(a);
      tr.surface_acc = plant.surface_acc(a, t);
      if (rep.ran[a]) {
        const AxisTickOutput<double>& out = loop->output(a);
        sim::record_controller_output(tr, loop->controller(a), out);
        (void)sim::tally_tick(out, k, t, r);
      }
      contract_failed = contract_failed || r.failed;
      if (o.record) r.ticks.push_back(tr);
      r.ticks_run = k + 1;
    }
    res.ticks_run = k + 1;
    if (o.stop_at_contract_failure && contract_failed) break;
    node.advance();
  }
  drain_logger();
  res.physical = plant.failure();
  res.stats = plant.stats();
  res.hash = plant.state_hash();
  res.loop = loop->counters();
  res.node = node.counters();
  if (o.record) res.samples = plant.samples();

  if (!o.out_dir.empty()) {
    sil::write_axis_traces(o.out_dir, c.host.sim, id, res.runs, res.files);
    recorder.commit();
    res.files.push_back("bus.log");
    write_physics_csv(o.out_dir + "/physics.csv", plant.samples(), plant.geometry().legs);
    res.files.push_back("physics.csv");
    tools::write_file_atomically(o.out_dir + "/summary.txt", summary_text(c, res));
    res.files.push_back("summary.txt");
  }
  return res;
}

}  // namespace

bool PhysicsRunResult::contract_failed() const {
  for (const auto& r : runs)
    if (r.failed) return true;
  return false;
}

double PhysicsRunResult::contract_fail_time() const {
  double t = -1.0;
  for (const auto& r : runs)
    if (r.failed && (t < 0.0 || r.fail_time < t)) t = r.fail_time;
  return t;
}

PhysicsRunResult run_physics(const PhysicsConfig& c, sim::ControllerKind id, const PhysicsRunOptions& o) {
  const sim::SimConfig& s = c.host.sim;
  PhysicsRunResult r;
  const bool built = fw::dispatch_controller<double>(id, s.N, s.n, [&](auto tag) {
    r = run_with<typename decltype(tag)::type>(c, id, o);
  });
  if (!built)
    throw std::runtime_error(std::string("cmpc-physics runs the firmware's controllers: horizon.N in {") +
                             fw::kFirmwareHorizonsText + "}, C1 with horizon.n = 1 (got N = " + std::to_string(s.N) +
                             ", n = " + std::to_string(s.n) + ")");
  return r;
}

void write_physics_csv(const std::string& path, const std::vector<PhysicsSample>& samples, int legs) {
  tools::AtomicFile f(path);
  f.write("t,phase,zmp_x,zmp_y,zmp_real_x,zmp_real_y,cop_x,cop_y,lip_zmp_x,lip_zmp_y,fz,contacts,clamped,"
          "com_x,com_y,com_z,com_vx,com_vy,com_vz,deck_acc_x,deck_acc_y,deck_acc_ref_x,deck_acc_ref_y,deck_x,deck_y,"
          "torso_x,torso_y,torso_z,torso_tilt");
  for (int i = 0; i < legs; ++i)
    f.printf(",foot%d_x,foot%d_y,foot%d_z,tilt%d,slip%d,share%d", i, i, i, i, i, i);
  f.write("\n");
  for (const PhysicsSample& s : samples) {
    f.printf("%.4f,%d,%.7g,%.7g,%.7g,%.7g,%.7g,%.7g,%.7g,%.7g,%.6g,%d,%d,%.7g,%.7g,%.7g,%.7g,%.7g,%.7g,%.7g,%.7g,%.7g,%.7g,"
             "%.7g,%.7g,%.7g,%.7g,%.7g,%.5g",
             s.t, s.phase, s.zmp_cmd[0], s.zmp_cmd[1], s.zmp_real[0], s.zmp_real[1], s.cop[0], s.cop[1], s.lip_zmp[0],
             s.lip_zmp[1], s.fz, s.contacts, s.clamped ? 1 : 0, s.com[0], s.com[1], s.com[2], s.com_vel[0],
             s.com_vel[1], s.com_vel[2], s.deck_acc[0], s.deck_acc[1], s.deck_acc_ref[0], s.deck_acc_ref[1],
             s.deck_pos[0], s.deck_pos[1], s.torso[0], s.torso[1], s.torso[2], s.torso_tilt);
    for (int i = 0; i < legs; ++i)
      f.printf(",%.7g,%.7g,%.7g,%.5g,%.5g,%.4g", s.foot[i][0], s.foot[i][1], s.foot[i][2], s.tilt[i], s.slip[i],
               s.share[i]);
    f.write("\n");
  }
  f.commit();
}

std::string summary_text(const PhysicsConfig& c, const PhysicsRunResult& r) {
  char b[2048];
  const PlantStats& s = r.stats;
  const double rms_cop = s.cop_samples ? std::sqrt(s.sum_sq_cop_error / static_cast<double>(s.cop_samples)) : 0.0;
  const double rms_lip = s.lip_samples ? std::sqrt(s.sum_sq_lip_gap / static_cast<double>(s.lip_samples)) : 0.0;
  std::snprintf(b, sizeof b,
                "controller = %s\nmodel = %s\nscenario = %s\nticks_planned = %lld\nticks_run = %lld\n"
                "contract_failed = %d\ncontract_fail_time = %.3f\ncontract_fail_tick_x = %lld\ncontract_fail_tick_y = %lld\n"
                "physical_failed = %d\nphysical_failure = %s\nphysical_fail_time = %.4f\nphysical_detail = %s\n"
                "cop_error_max_m = %.6g\ncop_error_rms_m = %.6g\nlip_gap_max_m = %.6g\nlip_gap_rms_m = %.6g\n"
                "clamped_steps = %lld\nsteps = %lld\nmax_tilt_rad = %.5g\nmax_slip_m = %.5g\nmin_com_z_m = %.5g\n"
                "max_swing_error_m = %.5g\nmax_touchdown_speed_mps = %.5g\nmujoco_warnings = %llu\nstate_hash = %016llx\n",
                sim::to_string(r.controller), to_string(c.phys.model), sim::to_string(c.host.sim.scenario.kind),
                static_cast<long long>(r.ticks_planned), static_cast<long long>(r.ticks_run), r.contract_failed() ? 1 : 0,
                r.contract_fail_time(), static_cast<long long>(r.runs[0].fail_tick),
                static_cast<long long>(r.runs[1].fail_tick), r.physical.failed() ? 1 : 0, to_string(r.physical.kind),
                r.physical.failed() ? r.physical.time : -1.0, r.physical.detail.empty() ? "-" : r.physical.detail.c_str(),
                s.max_cop_error, rms_cop, s.max_lip_gap, rms_lip, static_cast<long long>(s.clamped_steps),
                static_cast<long long>(s.steps), s.max_tilt, s.max_slip, s.min_com_z, s.max_swing_error,
                s.max_touchdown_speed, static_cast<unsigned long long>(s.warnings),
                static_cast<unsigned long long>(r.hash));
  return b;
}

}  // namespace cmpc::physics
