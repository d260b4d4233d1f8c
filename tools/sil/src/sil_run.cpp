#include "cmpc_sil/sil_run.hpp"

#include <cstdio>
#include <memory>
#include <stdexcept>

#include "cmpc_fw/loop_dispatch.hpp"
#include "cmpc_hal/fake_clock.hpp"
#include "cmpc_sil/bus_recorder.hpp"
#include "cmpc_sil/host_clock.hpp"
#include "cmpc_sim/scenario_runner.hpp"

namespace cmpc::sil {

namespace {

template <typename Controller>
SilResult run_with(const HostConfig& c, sim::ControllerKind id, const SilOptions& o) {
  hal::FakeClock clock(0);
  SteadyClock steady;
  const hal::MonotonicClock& timing = o.timing_clock ? *o.timing_clock : steady;
  auto bus = std::make_unique<hal::MemoryBus>(clock, 3, o.faults);
  hal::MemoryBusNode& fw_node = bus->node(0);
  hal::MemoryBusNode& plant_node = bus->node(1);
  hal::MemoryBusNode& logger = bus->node(2);
  std::int64_t stall_ns = 0;
  auto loop = std::make_unique<fw::ControlLoop<Controller>>(fw_node, clock, timing);
  const fw::LoopStatus ls = loop->configure(c.loop);
  if (ls != fw::LoopStatus::Ok)
    throw std::runtime_error(std::string("firmware refused the configuration: ") + fw::to_string(ls) +
                             (ls == fw::LoopStatus::ControllerRefused ? std::string(" (") + to_string(loop->controller_status()) + ")" : ""));
  // A certified wait (start policy wait) starts the walk with the longer initial stance: the run
  // lasts the wait longer, as the simulator's started_config (tools/sim/src/start_policy.cpp).
  HostConfig run = c;
  const fw::StartReport& start = loop->start_report();
  if (start.verdict == fw::StartVerdict::Wait) {
    run.sim.gait.T_init = start.T_init;
    if (run.sim.duration > 0.0) run.sim.duration += start.wait_s;
  }
  PlantNode plant(run, plant_node);
  loop->start_at(0);

  BusRecorder recorder(logger, o.out_dir);  // the bus as DIR/bus.log
  auto drain_logger = [&] { recorder.drain(); };

  SilResult res;
  res.controller = id;
  const double dt = c.sim.dt();
  const std::int64_t period = loop->period_ns();
  const auto ticks = static_cast<std::int64_t>(std::llround(run.sim.run_duration() / dt));
  for (int a = 0; a < 2; ++a) {
    sim::AxisRunResult r;
    r.controller = id;
    r.axis = a == 0 ? Axis::X : Axis::Y;
    r.bounds = c.loop.axis[a].bounds;
    r.ticks.reserve(static_cast<std::size_t>(ticks));
    res.runs.push_back(std::move(r));
  }
  if (o.keep_reports) {
    res.reports.reserve(static_cast<std::size_t>(ticks));
    res.received.reserve(static_cast<std::size_t>(ticks));
  }
  for (std::int64_t k = 0; k < ticks; ++k) {
    clock.set(k * period);
    for (const SilEvent& e : o.events) {
      if (e.k != k) continue;
      switch (e.kind) {
        case SilEvent::Kind::StopPlant: bus->stop_sender(1, e.param); break;
        case SilEvent::Kind::BusOff: bus->force_bus_off(0, e.param); break;
        case SilEvent::Kind::Supervisor: (void)plant.send_supervisor(e.command); break;
        case SilEvent::Kind::InjectPlant: bus->inject_next(1, e.fault, e.param); break;
        case SilEvent::Kind::StallFirmware: stall_ns = e.param; break;
        case SilEvent::Kind::Heartbeat: plant.set_heartbeat(e.param != 0); break;
        case SilEvent::Kind::EnableRequest: plant.set_enable_request(e.param != 0); break;
        case SilEvent::Kind::Accelerometers: plant.set_accelerometers(e.param != 0); break;
        case SilEvent::Kind::RestartSupervisor: plant.restart_supervisor(static_cast<std::uint8_t>(e.param)); break;
      }
    }
    const double t = static_cast<double>(k) * dt;
    sim::PlantState measured[2] = {plant.state(0), plant.state(1)};
    plant.publish(k);
    drain_logger();
    loop->wait_release();
    loop->run_released();
    clock.advance(stall_ns);  // a tick that took this long on the schedule's clock
    stall_ns = 0;
    const fw::TickReport& rep = loop->complete();
    drain_logger();
    // The plant reads at the end of the period; stalls and delays have played out by then.
    const bool got = plant.consume(clock.now_ns());
    res.flags_seen = static_cast<std::uint16_t>(res.flags_seen | rep.flags);
    if (o.keep_reports) {
      res.reports.push_back(rep);
      res.received.push_back(ReceivedSetpoint{got, plant.last_setpoint()});
    }
    for (int a = 0; a < 2; ++a) {
      sim::AxisRunResult& r = res.runs[static_cast<std::size_t>(a)];
      sim::TickRecord tr;
      tr.t = t;
      tr.zmp = plant.applied_zmp(a);
      tr.com = measured[a].com;
      tr.com_vel = measured[a].com_vel;
      tr.surface_acc = plant.surface_acc(a, t);
      tr.solve_us = o.timing ? static_cast<double>(rep.compute_ns) / 1000.0 : 0.0;
      if (rep.ran[a]) {
        const AxisTickOutput<double>& out = loop->output(a);
        sim::record_controller_output(tr, loop->controller(a), out);
        (void)sim::tally_tick(out, k, t, r);
      }
      r.ticks.push_back(tr);
      r.ticks_run = k + 1;
    }
    plant.advance(k);
  }
  drain_logger();
  res.ticks = ticks;
  res.loop = loop->counters();
  res.start = loop->start_report();
  res.fusion[0] = loop->fusion_counters(0);
  res.fusion[1] = loop->fusion_counters(1);
  res.schedule = loop->schedule();
  for (int a = 0; a < 2; ++a) {
    res.axis_counters[a] = loop->controller(a).counters();
    res.iteration_cap_hits += res.axis_counters[a].iteration_cap_hits;
  }
  res.plant = plant.counters();
  res.bus = bus->stats();
  res.fw_bus = fw_node.stats();
  res.plant_bus = plant_node.stats();
  for (std::size_t m = 0; m < proto::kMessageCount; ++m)
    res.fw_e2e[m] = loop->receiver().monitor(static_cast<proto::Message>(m)).counters();
  res.faults_logged = bus->fault_count();
  for (std::size_t i = 0; i < bus->fault_count(); ++i) {
    const hal::FaultEvent& e = bus->fault_log()[i];
    if (e.node < 2) ++res.faults_by_sender[e.node][static_cast<std::size_t>(e.kind)];
  }
  res.compute_median_ns = loop->compute().quantile_ns(0.5);
  res.compute_p99_ns = loop->compute().quantile_ns(0.99);
  res.compute_max_ns = loop->compute().max_ns();

  if (!o.out_dir.empty()) {
    write_axis_traces(o.out_dir, run.sim, id, res.runs, res.files);
    recorder.commit();
    res.files.push_back("bus.log");
  }
  return res;
}

}  // namespace

void write_axis_traces(const std::string& dir, const sim::SimConfig& c, sim::ControllerKind id,
                       const std::vector<sim::AxisRunResult>& runs, std::vector<std::string>& files) {
  const std::string scen = sim::to_string(c.scenario.kind);
  for (Axis axis : sim::moving_axes(c)) {
    const std::string name = scen + "_" + sim::to_string(id) + "_" + sim::axis_name(axis) + ".csv";
    sim::write_trace_csv(dir + "/" + name, runs[axis == Axis::X ? 0 : 1]);
    files.push_back(name);
  }
}

SilResult run_sil(const HostConfig& c, sim::ControllerKind id, const SilOptions& o) {
  SilResult r;
  const bool built = fw::dispatch_controller<double>(id, c.sim.N, c.sim.n, [&](auto tag) {
    r = run_with<typename decltype(tag)::type>(c, id, o);
  });
  if (!built)
    throw std::runtime_error(std::string("cmpc-sil runs the firmware's controllers: horizon.N in {") + fw::kFirmwareHorizonsText +
                             "}, C1 with horizon.n = 1 (got N = " + std::to_string(c.sim.N) + ", n = " + std::to_string(c.sim.n) + ")");
  return r;
}

}  // namespace cmpc::sil
