#include "cmpc_sil/sil_run.hpp"

#include <cstdio>
#include <memory>
#include <stdexcept>

#include "cmpc_fw/loop_dispatch.hpp"
#include "cmpc_hal/fake_clock.hpp"
#include "cmpc_sil/bus_recorder.hpp"
#include "cmpc_sil/host_clock.hpp"
#include "cmpc_sim/scenario_runner.hpp"
#include "cmpc_tools/atomic_output.hpp"

namespace cmpc::sil {

namespace {

// The feet on the ground at plan time t: each foot's latest landing (the queue's feet before its
// first slot, then every queued step whose single stance has ended), and which foot is in the air.
template <typename Queue>
void record_feet(const Queue& q, double t, PlanTick& pt) {
  FootBox<double> feet[2] = {q.foot(Foot::Left), q.foot(Foot::Right)};
  pt.stance = 'B';
  const double tol = 1e-9;
  for (int i = 0; i < q.count(); ++i) {
    const auto& s = q.step(i);
    const double start = static_cast<double>(q.start_of(i));
    if (t + tol < start) break;
    if (t + tol < start + static_cast<double>(s.t_ss)) {
      pt.stance = s.foot == Foot::Left ? 'R' : 'L';  // the swing foot is up
      break;
    }
    feet[s.foot == Foot::Left ? 0 : 1] = FootBox<double>{static_cast<double>(s.box.x), static_cast<double>(s.box.y),
                                                        static_cast<double>(s.box.hx), static_cast<double>(s.box.hy)};
  }
  pt.left[0] = feet[0].x;
  pt.left[1] = feet[0].y;
  pt.right[0] = feet[1].x;
  pt.right[1] = feet[1].y;
}

template <typename Loop>
PlanTick plan_tick(const Loop& loop, const fw::TickReport& rep, std::int64_t k, double dt, const PlantNode& plant,
                   const sim::PlantState measured[2]) {
  PlanTick pt;
  pt.k = k;
  pt.t = static_cast<double>(k) * dt;
  pt.status = loop.plan_status();
  // The plan clock in whole ticks (PlanClock carries 1 ms; the loop's plan time is gait_k dt).
  const double gk = std::nearbyint(pt.status.plan_clock_s / dt);
  pt.plan_t = gk * dt;
  pt.state = rep.state;
  pt.queued = loop.queue().count();
  for (int a = 0; a < 2; ++a) {
    pt.ran[a] = rep.ran[a];
    pt.zmp[a] = rep.zmp[a];
    pt.applied[a] = plant.applied_zmp(a);
    pt.com[a] = measured[a].com;
    pt.com_vel[a] = measured[a].com_vel;
    const Interval<double> r = loop.queue().region(pt.plan_t, a == 0 ? Axis::X : Axis::Y);
    pt.region_lo[a] = r.lo;
    pt.region_hi[a] = r.hi;
  }
  record_feet(loop.queue(), pt.plan_t, pt);
  return pt;
}

template <typename Controller>
SilResult run_with(const HostConfig& c, sim::ControllerKind id, const SilOptions& o) {
  hal::FakeClock clock(0);
  SteadyClock steady;
  const hal::MonotonicClock& timing = o.timing_clock ? *o.timing_clock : steady;
  // A planner run has a fourth node, the planner's (the others' frames and faults as without it).
  auto bus = std::make_unique<hal::MemoryBus>(clock, c.has_planner() ? 4 : 3, o.faults);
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
  std::unique_ptr<tools::PlannerNode> planner;
  if (c.has_planner()) planner = std::make_unique<tools::PlannerNode>(c.loop.protocol, bus->node(3), c.planner);
  bool planner_on = true;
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
    if (o.stop && o.stop()) throw SilInterrupted();  // the recorder's temporary is discarded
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
        case SilEvent::Kind::Planner: planner_on = e.param != 0; break;
      }
    }
    const double t = static_cast<double>(k) * dt;
    sim::PlantState measured[2] = {plant.state(0), plant.state(1)};
    // The planner's frames go before the plant's burst: they reach this tick.
    if (planner && planner_on) planner->poll(k, clock.now_ns());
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
    ++res.state_ticks[static_cast<std::size_t>(rep.state) % proto::kLoopStateCount];
    if (res.states_entered.empty() || res.states_entered.back() != rep.state) res.states_entered.push_back(rep.state);
    if (o.keep_reports) {
      res.reports.push_back(rep);
      res.received.push_back(ReceivedSetpoint{got, plant.last_setpoint()});
    }
    if (planner) res.plan_ticks.push_back(plan_tick(*loop, rep, k, dt, plant, measured));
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
  res.first_state_failure_k = plant.first_state_failure_k();
  res.state_encode_failures = plant.state_encode_failures();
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
  if (planner) {
    res.plans = planner->plans();
    res.planner = planner->counters();
    // The node read each answer a period late: the tick that answered is the first from the
    // plan's own whose PlanStatus carries it (lock-step: frames sent before tick k reach tick k).
    for (tools::SentPlan& p : res.plans) {
      if (p.answer == tools::kNoAnswer) continue;
      for (std::size_t k = static_cast<std::size_t>(p.tick_sent); k < res.plan_ticks.size(); ++k) {
        const proto::PlanStatusMsg& st = res.plan_ticks[k].status;
        if (st.plan_id == p.plan_id && st.answer == p.answer) {
          p.answer_tick = static_cast<std::int64_t>(k);
          break;
        }
      }
    }
  }

  if (!o.out_dir.empty()) {
    write_axis_traces(o.out_dir, run.sim, id, res.runs, res.files);
    if (planner) write_plan_outputs(o.out_dir, res.plans, &res.plan_ticks, res.files);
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

namespace {
const char* answer_name(std::uint8_t a) {
  return a < 8 ? proto::kPlanAnswerNames[a] : "none";  // kNoAnswer: never answered
}
}  // namespace

std::string planner_summary(const std::vector<tools::SentPlan>& plans, const tools::PlannerCounters& c) {
  std::uint64_t by_answer[9] = {};
  for (const tools::SentPlan& p : plans) ++by_answer[p.answer < 8 ? p.answer : 8];
  std::string s = "planner: " + std::to_string(plans.size()) + " plans sent, answers";
  bool any = false;
  for (int a = 0; a < 9; ++a) {
    if (by_answer[a] == 0) continue;
    s += std::string(any ? "," : "") + " " + (a < 8 ? proto::kPlanAnswerNames[a] : "none") + " " + std::to_string(by_answer[a]);
    any = true;
  }
  if (!any) s += " none";
  s += "; heartbeats " + std::to_string(c.heartbeats) + ", frames " + std::to_string(c.frames_sent) + ", send failures " +
       std::to_string(c.send_failures) + ", unanswered " + std::to_string(c.unanswered);
  return s;
}

void write_plan_outputs(const std::string& dir, const std::vector<tools::SentPlan>& sent, const std::vector<PlanTick>* ticks_in,
                        std::vector<std::string>& files) {
  tools::AtomicFile plans(dir + "/plan.csv");
  plans.printf("plan_id,kind,tick_sent,first_index,steps,start_time,frames_planned,frames_sent,answer,answer_tick,"
               "expected\n");
  tools::AtomicFile steps(dir + "/plan_steps.csv");
  steps.printf("plan_id,kind,answer,index,foot,x,y,yaw,start_time,t_ss,t_ds\n");
  for (const tools::SentPlan& p : sent) {
    const int e = tools::expected_answer(p.kind);
    plans.printf("%u,%s,%lld,%d,%zu,%.3f,%d,%d,%s,%lld,%s\n", p.plan_id, tools::to_string(p.kind),
                 static_cast<long long>(p.tick_sent), p.first_index, p.steps.size(), static_cast<double>(p.start_ms) * 1e-3,
                 p.frames_planned, p.frames_sent, answer_name(p.answer), static_cast<long long>(p.answer_tick),
                 e < 0 ? "accepted" : proto::kPlanAnswerNames[e]);
    for (const tools::ScriptStep& s : p.steps)
      steps.printf("%u,%s,%s,%d,%s,%.17g,%.17g,%.17g,%.3f,%.3f,%.3f\n", p.plan_id, tools::to_string(p.kind),
                   answer_name(p.answer), s.index, s.foot == Foot::Left ? "left" : "right", s.x, s.y, s.yaw,
                   static_cast<double>(s.start_ms) * 1e-3, static_cast<double>(s.t_ss_ms) * 1e-3,
                   static_cast<double>(s.t_ds_ms) * 1e-3);
  }
  plans.commit();
  steps.commit();
  files.push_back("plan.csv");
  files.push_back("plan_steps.csv");
  if (ticks_in == nullptr) return;
  tools::AtomicFile ticks(dir + "/plan_ticks.csv");
  ticks.printf("k,t,plan_t,state,ran,active_step,steps_left,walking,plan_id,answer,queued,stance,zmp_x,zmp_y,"
               "applied_x,applied_y,com_x,com_y,com_vel_x,com_vel_y,region_x_lo,region_x_hi,region_y_lo,region_y_hi,"
               "left_x,left_y,right_x,right_y\n");
  for (const PlanTick& t : *ticks_in)
    ticks.printf("%lld,%.17g,%.17g,%s,%d,%u,%u,%d,%u,%s,%d,%c,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,"
                 "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n",
                 static_cast<long long>(t.k), t.t, t.plan_t, proto::to_string(t.state), t.ran[0] && t.ran[1] ? 1 : 0,
                 t.status.active_step, t.status.steps_left, t.status.walking ? 1 : 0, t.status.plan_id,
                 answer_name(t.status.answer), t.queued, t.stance, t.zmp[0], t.zmp[1], t.applied[0], t.applied[1],
                 t.com[0], t.com[1], t.com_vel[0], t.com_vel[1], t.region_lo[0], t.region_hi[0], t.region_lo[1],
                 t.region_hi[1], t.left[0], t.left[1], t.right[0], t.right[1]);
  ticks.commit();
  files.push_back("plan_ticks.csv");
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
