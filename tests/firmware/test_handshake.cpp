// The enable handshake and the supervisor's heartbeat (firmware/include/cmpc_fw/loop_state.hpp),
// in cmpc-sil runs where the plant node doubles as the supervisor: no setpoint before an enable
// that comes while every input is fresh, a lost heartbeat stops the robot, a restarted
// supervisor is obeyed, a Disable needs the enable withdrawn and renewed.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <memory>

#include "cmpc_fw/control_loop.hpp"
#include "cmpc_hal/fake_clock.hpp"
#include "cmpc_hal/memory_bus.hpp"
#include "fw_test_support.hpp"

#include <CppUTest/TestHarness.h>
// After TestHarness.h, which it needs.
#include <CppUTest/MemoryLeakWarningPlugin.h>

using cmpc::sil::SilEvent;
using cmpc::sim::ControllerKind;
namespace fw = cmpc::fw;
namespace proto = cmpc::proto;
namespace hal = cmpc::hal;
using cmpc_fw_test::event;
using cmpc_fw_test::first_in;
using cmpc_fw_test::supervisor;
using fw::LoopState;

TEST_GROUP(Handshake){
  void setup() override { MemoryLeakWarningPlugin::saveAndDisableNewDeleteOverloads(); }
  void teardown() override { MemoryLeakWarningPlugin::restoreNewDeleteOverloads(); }
};

// Nothing on the bus but the loop and a listener: status frames, never a setpoint.
TEST(Handshake, NoSetpointOnAnEmptyBus) {
  const cmpc::sil::HostConfig hc = cmpc_fw_test::paper({"scenario.kind=sine"});
  CHECK_FALSE(hc.loop.start_enabled);  // the default
  hal::FakeClock clock(0);
  hal::MemoryBus bus(clock, 2, hal::FaultConfig{});
  auto loop = std::make_unique<fw::ControlLoop<cmpc::ContingencyAxisController<double, 100, 1>>>(bus.node(0), clock, clock);
  CHECK(loop->configure(hc.loop) == fw::LoopStatus::Ok);
  loop->start_at(0);
  int statuses = 0;
  for (std::int64_t k = 0; k < 20; ++k) {
    clock.set(k * loop->period_ns());
    const fw::TickReport& rep = loop->step();
    CHECK(rep.state == LoopState::WaitingForState);
    CHECK_FALSE(rep.setpoint_sent);
    hal::TimestampedFrame f;
    while (bus.node(1).receive(f) == hal::ReceiveResult::Frame) {
      proto::Message m;
      CHECK(proto::message_for_id(hc.loop.protocol, f.frame.id, m));
      CHECK(m != proto::Message::ZmpSetpoint);
      proto::DecodedFrame d;
      proto::ControllerStatusMsg st;
      if (proto::decode(hc.loop.protocol, f.frame, d) == proto::DecodeStatus::Ok && proto::unpack(d, st)) {
        CHECK(st.state == LoopState::WaitingForState);
        CHECK(st.fault_flags & proto::kFaultHeartbeatStale);
        ++statuses;
      }
    }
  }
  LONGS_EQUAL(20, statuses);
  CHECK_EQUAL(0u, loop->counters().setpoints_sent);
}

// Fresh state and accelerometers but no supervisor: armed (Standby), no setpoint, for the whole run.
TEST(Handshake, NoSetpointWithoutTheSupervisorsEnable) {
  const cmpc::sil::HostConfig hc = cmpc_fw_test::paper({"scenario.kind=sine", "plant.supervisor=false"});
  const cmpc::sil::SilResult r = cmpc::sil::run_sil(hc, ControllerKind::Contingency, cmpc_fw_test::quiet());
  for (const fw::TickReport& t : r.reports) {
    CHECK(t.state == LoopState::Standby);
    CHECK_FALSE(t.setpoint_sent);
  }
  CHECK_EQUAL(0u, r.loop.setpoints_sent);
  CHECK_EQUAL(0u, r.plant.setpoints);
}

// The walk starts on the tick the enable arrives: the gait clock's tick 0 is that tick.
TEST(Handshake, TheWalkStartsWithTheEnable) {
  const cmpc::sil::HostConfig hc = cmpc_fw_test::paper({"scenario.kind=sine", "plant.supervisor=false"});
  cmpc::sil::SilOptions o = cmpc_fw_test::quiet();
  o.events = {event(20, SilEvent::Kind::Heartbeat, 1)};
  const cmpc::sil::SilResult r = cmpc::sil::run_sil(hc, ControllerKind::Contingency, o);
  LONGS_EQUAL(20, first_in(r, LoopState::Running));
  for (std::size_t k = 0; k < 20; ++k) CHECK_FALSE(r.reports[k].setpoint_sent);
  CHECK(r.reports[20].setpoint_sent);
  LONGS_EQUAL(0, r.reports[20].k);
  LONGS_EQUAL(5, r.reports[25].k);
  // The usual run: the handshake completes at tick 0, nothing is added before the walk.
  const cmpc::sil::SilResult usual =
      cmpc::sil::run_sil(cmpc_fw_test::paper({"scenario.kind=sine"}), ControllerKind::Contingency, cmpc_fw_test::quiet());
  CHECK(usual.reports[0].state == LoopState::Running);
  CHECK(usual.reports[0].setpoint_sent);
  LONGS_EQUAL(0, usual.reports[0].k);
}

// The heartbeat stops at tick 50: 100 ms later the loop is in a safe stop (latched): the gait
// clock frozen, the setpoint within the support the feet gave then, rate-limited.
TEST(Handshake, HeartbeatLossStopsTheRobot) {
  const cmpc::sil::HostConfig hc = cmpc_fw_test::paper({"scenario.kind=sine", "run.duration=4"});
  cmpc::sil::SilOptions o = cmpc_fw_test::quiet();
  o.events = {event(50, SilEvent::Kind::Heartbeat, 0)};
  const cmpc::sil::SilResult r = cmpc::sil::run_sil(hc, ControllerKind::Contingency, o);
  // Last heartbeat at 0.49 s; silent more than 100 ms at tick 60.
  CHECK(r.reports[59].state == LoopState::Running);
  LONGS_EQUAL(60, first_in(r, LoopState::SafeStop));
  CHECK_FALSE(r.reports[59].flags & proto::kFaultHeartbeatStale);  // the timeout not yet passed
  CHECK(r.reports[60].flags & proto::kFaultHeartbeatStale);
  cmpc::ZmpRegionPlan<double> plan;
  CHECK(plan.configure(hc.loop.gait) == cmpc::Status::Ok);
  const double step = hc.loop.zmp_slew_m_per_s * 0.01;
  for (std::size_t k = 60; k < r.reports.size(); ++k) {
    CHECK(r.reports[k].state == LoopState::SafeStop);
    CHECK(r.reports[k].latched & proto::kLatchedHeartbeatLost);
    CHECK(r.received[k].got && r.received[k].setpoint.stop);
    LONGS_EQUAL(60, r.reports[k].k);  // the gait clock frozen at entry
    for (int a = 0; a < 2; ++a) {
      CHECK(std::fabs(r.reports[k].zmp[a] - r.reports[k - 1].zmp[a]) <= step + 1e-12);
      const cmpc::Interval<double> support = fw::stop_support(plan, 0.6, a == 0 ? cmpc::Axis::X : cmpc::Axis::Y);
      if (k > 70) CHECK(r.reports[k].zmp[a] >= support.lo && r.reports[k].zmp[a] <= support.hi);
    }
  }
  CHECK_EQUAL(1u, r.loop.safe_stop_entries);
}

// Lost in the initial double stance (the COM nearly at rest over both feet): the safe stop
// balances the robot on the states that still come -- after 3 s the COM stands within the
// support, nearly still. (Mid-walk, a LIP whose DCM is past the stance foot cannot be stopped
// without a step: the ZMP then stays at the support's edge, the test above.)
TEST(Handshake, TheSafeStopBalancesOnFreshStates) {
  cmpc::sil::HostConfig hc = cmpc_fw_test::paper({"scenario.kind=sine", "run.duration=4"});
  hc.loop.heartbeat_timeout_ns = 20 * 1000000;
  cmpc::sil::SilOptions o = cmpc_fw_test::quiet();
  o.events = {event(2, SilEvent::Kind::Heartbeat, 0)};
  const cmpc::sil::SilResult r = cmpc::sil::run_sil(hc, ControllerKind::Contingency, o);
  LONGS_EQUAL(4, first_in(r, LoopState::SafeStop));
  cmpc::ZmpRegionPlan<double> plan;
  CHECK(plan.configure(hc.loop.gait) == cmpc::Status::Ok);
  for (int a = 0; a < 2; ++a) {
    const cmpc::Interval<double> support = fw::stop_support(plan, 0.04, a == 0 ? cmpc::Axis::X : cmpc::Axis::Y);
    const cmpc::sim::TickRecord& last = r.runs[static_cast<std::size_t>(a)].ticks.back();
    CHECK(last.com >= support.lo && last.com <= support.hi);
    CHECK(std::fabs(last.com_vel) < 0.01);
  }
}

// After five commands (counters 0..4) the supervisor restarts: its counters start again at 0.
// Within the counter timeout the second frame of the new sequence is obeyed (the first reads as a
// wrong sequence); after it, the first.
TEST(Handshake, ARestartedSupervisorsDisableIsObeyed) {
  const cmpc::sil::HostConfig hc = cmpc_fw_test::paper({"scenario.kind=sine", "run.duration=2"});
  cmpc::sil::SilOptions o = cmpc_fw_test::quiet();
  for (std::int64_t k = 5; k < 10; ++k) o.events.push_back(supervisor(k, proto::SupervisorCommand::ResetFaults));
  o.events.push_back(event(20, SilEvent::Kind::RestartSupervisor, 0));
  o.events.push_back(supervisor(20, proto::SupervisorCommand::Disable));
  o.events.push_back(supervisor(21, proto::SupervisorCommand::Disable));
  const cmpc::sil::SilResult r = cmpc::sil::run_sil(hc, ControllerKind::Contingency, o);
  CHECK(r.reports[20].state == LoopState::Running);
  CHECK(r.reports[21].state == LoopState::Disabled);
  CHECK(r.reports.back().state == LoopState::Disabled);
  CHECK_EQUAL(1u, r.fw_e2e[proto::index(proto::Message::SupervisorCommand)].wrong_sequence);
  CHECK_EQUAL(0u, r.fw_e2e[proto::index(proto::Message::SupervisorCommand)].repeated);

  cmpc::sil::SilOptions late = cmpc_fw_test::quiet();
  for (std::int64_t k = 5; k < 10; ++k) late.events.push_back(supervisor(k, proto::SupervisorCommand::ResetFaults));
  late.events.push_back(event(130, SilEvent::Kind::RestartSupervisor, 0));
  late.events.push_back(supervisor(130, proto::SupervisorCommand::Disable));  // 1.21 s after the last
  const cmpc::sil::SilResult q = cmpc::sil::run_sil(hc, ControllerKind::Contingency, late);
  CHECK(q.reports[129].state == LoopState::Running);
  CHECK(q.reports[130].state == LoopState::Disabled);
}

// A Disable holds until the supervisor withdraws its enable (Standby) and renews it (Running,
// the setpoint rate-limited from the last one sent).
TEST(Handshake, ADisableNeedsTheEnableWithdrawnAndRenewed) {
  const cmpc::sil::HostConfig hc = cmpc_fw_test::paper({"scenario.kind=sine"});
  cmpc::sil::SilOptions o = cmpc_fw_test::quiet();
  o.events = {supervisor(10, proto::SupervisorCommand::Disable), event(30, SilEvent::Kind::EnableRequest, 0),
              event(40, SilEvent::Kind::EnableRequest, 1)};
  const cmpc::sil::SilResult r = cmpc::sil::run_sil(hc, ControllerKind::Contingency, o);
  for (std::size_t k = 10; k < 30; ++k) {
    CHECK(r.reports[k].state == LoopState::Disabled);
    CHECK_FALSE(r.reports[k].setpoint_sent);
  }
  for (std::size_t k = 30; k < 40; ++k) {
    CHECK(r.reports[k].state == LoopState::Standby);
    CHECK_FALSE(r.reports[k].setpoint_sent);
  }
  CHECK(r.reports[40].state == LoopState::Running);
  CHECK(r.reports[40].setpoint_sent);
  const double step = hc.loop.zmp_slew_m_per_s * 0.01;
  for (int a = 0; a < 2; ++a) CHECK(std::fabs(r.reports[40].zmp[a] - r.reports[9].zmp[a]) <= step + 1e-12);
  CHECK_EQUAL(static_cast<std::uint64_t>(r.ticks) - 30u, r.loop.setpoints_sent);
  CHECK_EQUAL(static_cast<std::uint64_t>(r.ticks), r.loop.status_sent);
}

// start_enabled (bench runs without a supervisor) takes the enable as given.
TEST(Handshake, StartEnabledNeedsNoSupervisor) {
  const cmpc::sil::HostConfig hc =
      cmpc_fw_test::paper({"scenario.kind=sine", "plant.supervisor=false", "firmware.start_enabled=true"});
  const cmpc::sil::SilResult r = cmpc::sil::run_sil(hc, ControllerKind::Contingency, cmpc_fw_test::quiet());
  CHECK(r.reports[0].state == LoopState::Running);
  CHECK_EQUAL(static_cast<std::uint64_t>(r.ticks), r.loop.setpoints_sent);
}
