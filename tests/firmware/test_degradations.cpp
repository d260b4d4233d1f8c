// Every degradation of the loop, driven through the in-memory bus's fault injection in a cmpc-sil
// run: it enters the stated mode, flags it, does not crash, and the counters add up.
#include <cmath>
#include <cstdint>
#include <memory>

#include "cmpc/disturbance_envelope.hpp"
#include "cmpc_fw/control_loop.hpp"
#include "cmpc_hal/fake_clock.hpp"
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

namespace {

constexpr std::int64_t kMs = 1000000;

hal::CanFilter only(proto::Message m) {
  hal::CanFilter f;
  f.id = proto::can_id(proto::ProtocolConfig{}, m);
  f.mask = hal::CanFrame::kStandardIdMask;
  return f;
}

}  // namespace

TEST_GROUP(Degradations){
  // Host code (config loader statics) that CppUTest would report as leaks; LeakSanitizer checks.
  void setup() override { MemoryLeakWarningPlugin::saveAndDisableNewDeleteOverloads(); }
  void teardown() override { MemoryLeakWarningPlugin::restoreNewDeleteOverloads(); }
};

TEST(Degradations, NoFreshAccelerationUsesTheFullBounds) {
  // The walk does not start without the accelerometers; once it is on, their loss degrades it:
  // they go silent at tick 1 (tick 1 still has tick 0's, 10 ms old).
  const cmpc::sil::HostConfig hc = cmpc_fw_test::paper({"scenario.kind=sine"});
  cmpc::sil::SilOptions never = cmpc_fw_test::quiet();
  never.events = {event(0, SilEvent::Kind::Accelerometers, 0)};
  const cmpc::sil::SilResult n = cmpc::sil::run_sil(hc, ControllerKind::Contingency, never);
  for (const fw::TickReport& t : n.reports) CHECK(t.state == fw::LoopState::WaitingForState);
  CHECK_EQUAL(0u, n.loop.setpoints_sent);

  cmpc::sil::SilOptions o = cmpc_fw_test::quiet();
  o.events = {event(1, SilEvent::Kind::Accelerometers, 0)};
  const cmpc::sil::SilResult r = cmpc::sil::run_sil(hc, ControllerKind::Contingency, o);
  CHECK_EQUAL(static_cast<std::uint64_t>(2 * (r.ticks - 2)), r.loop.accel_unknown_ticks);
  for (std::size_t k = 2; k < r.reports.size(); ++k) {
    const fw::TickReport& t = r.reports[k];
    CHECK((t.flags & fw::kFaultAccelUnknown) != 0);
    CHECK(t.measurement[0].surface_acc_unknown);
    LONGS_EQUAL(0, t.sources_used[0]);
    CHECK(t.setpoint_sent);
    CHECK(t.state == fw::LoopState::Running);
  }
  // C1's stability terms are those of a flat envelope at a_max (upper) and a_min (lower).
  for (int a = 0; a < 2; ++a) {
    const cmpc::AxisControllerParams<double>& p = hc.loop.axis[a];
    const double omega = std::sqrt(p.model.g / p.model.l);
    const auto up = cmpc::make_envelope(p.bounds, p.bounds.a_max).upper;
    const auto lo = cmpc::make_envelope(p.bounds, p.bounds.a_min).lower;
    const double bu = cmpc::envelope_integral(up, omega, p.horizon_time, p.tail);
    const double bl = cmpc::envelope_integral(lo, omega, p.horizon_time, p.tail);
    const cmpc::sim::TickRecord& last = r.runs[static_cast<std::size_t>(a)].ticks.back();
    DOUBLES_EQUAL(bu, last.b_u, 1e-15);
    DOUBLES_EQUAL(bl, last.b_l, 1e-15);
  }
}

TEST(Degradations, CorruptedOrOutlyingAccelerometersAreExcluded) {
  // Four sensors: sensor 2 is biased by 0.5 m/s^2 (an outlier every tick), sensor 0's frames are
  // corrupted now and then; the median of the rest is used.
  cmpc::sil::HostConfig hc = cmpc_fw_test::paper(
      {"scenario.kind=sine", "firmware.accel_sources=4", "plant.accel_count=4", "plant.bias2=0.5"});
  cmpc::sil::SilOptions o = cmpc_fw_test::quiet();
  o.faults.target = only(proto::Message::SurfaceAccel0);
  o.faults.rate(hal::FaultKind::Corrupt) = 200000;
  const cmpc::sil::SilResult r = cmpc::sil::run_sil(hc, ControllerKind::Contingency, o);
  const std::uint64_t corrupt = r.bus.faults[static_cast<std::size_t>(hal::FaultKind::Corrupt)];
  CHECK(corrupt > 5);
  // Every corruption detected by the E2E CRC.
  CHECK_EQUAL(corrupt, r.fw_e2e[proto::index(proto::Message::SurfaceAccel0)].corrupted);
  for (int a = 0; a < 2; ++a) {
    CHECK_EQUAL(static_cast<std::uint64_t>(r.ticks), r.fusion[a].excluded_band);  // sensor 2, every tick
    CHECK_EQUAL(corrupt, r.fusion[a].excluded_e2e);
    // used + excluded = 4 sources every tick
    CHECK_EQUAL(static_cast<std::uint64_t>(4 * r.ticks),
                r.fusion[a].used + r.fusion[a].excluded_band + r.fusion[a].excluded_e2e + r.fusion[a].excluded_stale +
                    r.fusion[a].excluded_range);
  }
  for (const fw::TickReport& t : r.reports) {
    CHECK((t.flags & fw::kFaultAccelExcluded) != 0);
    CHECK(t.sources_used[0] >= 1);
  }
  CHECK_EQUAL(0u, r.loop.accel_unknown_ticks);
}

TEST(Degradations, StaleStateHoldsThenSafeStopUntilReset) {
  // The plant goes silent for 100 ms at tick 40; the loop holds its last setpoint once the state
  // is older than 1.5 periods, enters the safe stop once it is older than 50 ms and stays there
  // after the plant is back, until ResetFaults at tick 90.
  const cmpc::sil::HostConfig hc = cmpc_fw_test::paper({"scenario.kind=sine"});
  cmpc::sil::SilOptions o = cmpc_fw_test::quiet();
  o.events = {event(40, SilEvent::Kind::StopPlant, 100 * kMs),
              supervisor(90, proto::SupervisorCommand::ResetFaults)};
  const cmpc::sil::SilResult r = cmpc::sil::run_sil(hc, ControllerKind::Contingency, o);
  const auto& rep = r.reports;
  // Tick 40 has tick 39's state, 10 ms old: still fresh (an age, not "a frame since the last tick").
  CHECK_FALSE(rep[40].flags & fw::kFaultStateStale);
  CHECK(rep[40].ran[0]);
  // Holding: the setpoint of tick 40 while the state is missing, before the safe stop.
  for (std::size_t k = 41; k < 45; ++k) {
    CHECK(rep[k].flags & fw::kFaultStateStale);
    CHECK(rep[k].state == fw::LoopState::Holding);
    DOUBLES_EQUAL(rep[40].zmp[0], rep[k].zmp[0], 0.0);
    DOUBLES_EQUAL(rep[40].zmp[1], rep[k].zmp[1], 0.0);
  }
  // Last state at 39 * 10 ms; older than 50 ms at tick 45.
  for (std::size_t k = 45; k < 90; ++k) {
    CHECK(rep[k].state == fw::LoopState::SafeStop);
    CHECK(rep[k].latched & proto::kLatchedStateLost);
    CHECK_FALSE(rep[k].ran[0]);
  }
  CHECK(rep[60].setpoint_sent);
  CHECK_FALSE(rep[60].flags & fw::kFaultStateStale);  // the plant is back: the safe stop is latched
  CHECK(rep[90].state == fw::LoopState::Running);
  CHECK(rep[90].ran[0]);
  CHECK_EQUAL(0, rep[90].latched);
  CHECK_EQUAL(1u, r.loop.safe_stop_entries);
  CHECK_EQUAL(1u, r.loop.resets);
  CHECK_EQUAL(45u, r.loop.safe_stop_ticks);
  CHECK_EQUAL(4u, r.loop.holding_ticks);
  CHECK_EQUAL(9u, r.loop.state_stale_ticks);  // ticks 41..49
}

TEST(Degradations, FollowPlanCommandsTheRegionCentre) {
  cmpc::sil::HostConfig hc = cmpc_fw_test::paper({"scenario.kind=sine"});
  hc.loop.safe_stop_policy = fw::SafeStopPolicy::FollowPlan;
  cmpc::sil::SilOptions o = cmpc_fw_test::quiet();
  o.events = {event(20, SilEvent::Kind::StopPlant, 200 * kMs)};
  const cmpc::sil::SilResult r = cmpc::sil::run_sil(hc, ControllerKind::Regular, o);
  // The centre of the gait's support region at t_k, from core's plan, once the slew caught up.
  cmpc::RegularAxisController<double, 100> ref;
  CHECK(ref.configure(hc.loop.axis[1], hc.loop.gait, cmpc::Axis::Y, hc.loop.solver) == cmpc::Status::Ok);
  int checked = 0;
  for (const fw::TickReport& t : r.reports)
    if (t.state == fw::LoopState::SafeStop && !(t.flags & fw::kFaultSlewing)) {
      DOUBLES_EQUAL(ref.formulation().region_centre(t.k), t.zmp[1], 0.0);
      ++checked;
    }
  CHECK(checked > 10);
}

TEST(Degradations, InfeasibleQpUsesTheFallbackFlagged) {
  // The paper's random scenario makes C2 infeasible on x at tick 48.
  const cmpc::sil::HostConfig hc = cmpc_fw_test::paper({"scenario.kind=random"});
  const cmpc::sil::SilResult r = cmpc::sil::run_sil(hc, ControllerKind::Regular, cmpc_fw_test::quiet());
  std::uint64_t fallbacks = 0;
  for (const fw::TickReport& t : r.reports)
    for (int a = 0; a < 2; ++a)
      if (t.ran[a] && t.outcome[a] != cmpc::TickOutcome::HardSolved) {
        ++fallbacks;
        CHECK(t.flags & fw::kFaultFallback);
        CHECK(t.state == fw::LoopState::Running);
      }
  CHECK(fallbacks > 0);
  CHECK_EQUAL(fallbacks, r.loop.fallback_ticks);
  CHECK(r.reports[48].outcome[0] == cmpc::TickOutcome::InfeasibleFallback);
  // Core's counters agree with the loop's: every fallback here is a closed-form infeasible tick.
  CHECK_EQUAL(fallbacks, r.axis_counters[0].closed_form_infeasible + r.axis_counters[1].closed_form_infeasible);
  CHECK_EQUAL(static_cast<std::uint64_t>(r.ticks), r.axis_counters[0].ticks);
}

TEST(Degradations, OverrunsInARowEnterTheSafeStop) {
  // Ticks 10, 11 and 30, 31, 32 take 12 ms of a 10 ms period (on the schedule's clock). Each starts
  // late by the previous one's excess, none by a whole period: overruns, no missed periods.
  const cmpc::sil::HostConfig hc = cmpc_fw_test::paper({"scenario.kind=sine", "firmware.overrun_limit=3"});
  cmpc::sil::SilOptions o = cmpc_fw_test::quiet();
  o.events = {event(10, SilEvent::Kind::StallFirmware, 12 * kMs), event(11, SilEvent::Kind::StallFirmware, 12 * kMs),
              event(30, SilEvent::Kind::StallFirmware, 12 * kMs), event(31, SilEvent::Kind::StallFirmware, 12 * kMs),
              event(32, SilEvent::Kind::StallFirmware, 12 * kMs)};
  const cmpc::sil::SilResult r = cmpc::sil::run_sil(hc, ControllerKind::Contingency, o);
  CHECK_EQUAL(5u, r.schedule.overruns);
  CHECK_EQUAL(0u, r.schedule.missed_periods);
  CHECK_EQUAL(1u, r.loop.safe_stop_entries);
  // Two in a row (ticks 10, 11) are not enough; the third of 30..32 is.
  CHECK(r.reports[20].state == fw::LoopState::Running);
  CHECK(r.reports[11].flags & fw::kFaultOverrun);  // reported on the tick after the late one
  CHECK(r.reports[32].state == fw::LoopState::Running);
  CHECK(r.reports[33].state == fw::LoopState::SafeStop);
  CHECK(r.reports[33].latched & proto::kLatchedOverruns);
  CHECK(r.reports.back().state == fw::LoopState::SafeStop);
}

TEST(Degradations, BusOffIsRecoveredAndFlagged) {
  const cmpc::sil::HostConfig hc = cmpc_fw_test::paper({"scenario.kind=sine"});
  cmpc::sil::SilOptions o = cmpc_fw_test::quiet();
  o.events = {event(20, SilEvent::Kind::BusOff, 35 * kMs)};
  const cmpc::sil::SilResult r = cmpc::sil::run_sil(hc, ControllerKind::Contingency, o);
  CHECK(r.loop.bus_off_ticks >= 3);
  CHECK(r.loop.recovery_attempts >= 1);
  CHECK_EQUAL(1u, r.loop.recoveries);
  CHECK(r.loop.send_failures > 0);
  CHECK_EQUAL(1u, r.fw_bus.bus_off_events);
  bool flagged = false;
  for (const fw::TickReport& t : r.reports) flagged = flagged || (t.flags & fw::kFaultBusOff);
  CHECK(flagged);
  CHECK(r.reports.back().setpoint_sent);  // back on the bus
}

TEST(Degradations, DisableStopsSetpointsNotStatus) {
  const cmpc::sil::HostConfig hc = cmpc_fw_test::paper({"scenario.kind=sine"});
  cmpc::sil::SilOptions o = cmpc_fw_test::quiet();
  o.events = {supervisor(10, proto::SupervisorCommand::Disable), event(25, SilEvent::Kind::EnableRequest, 0),
              event(30, SilEvent::Kind::EnableRequest, 1)};
  const cmpc::sil::SilResult r = cmpc::sil::run_sil(hc, ControllerKind::Contingency, o);
  for (std::size_t k = 10; k < 30; ++k) {
    CHECK_FALSE(r.reports[k].setpoint_sent);
    CHECK(r.reports[k].state == (k < 25 ? fw::LoopState::Disabled : fw::LoopState::Standby));
  }
  CHECK(r.reports[30].setpoint_sent);
  CHECK_EQUAL(static_cast<std::uint64_t>(r.ticks), r.loop.status_sent);
  CHECK_EQUAL(static_cast<std::uint64_t>(r.ticks - 20), r.loop.setpoints_sent);
  CHECK_EQUAL(1u, r.loop.supervisor_commands);
  CHECK_EQUAL(15u, r.loop.disabled_ticks);
}

TEST(Degradations, RandomFaultsAreAllAccountedFor) {
  // Drops, corruptions, duplicates and reorders on every frame, isolated by a gap so each
  // detection can be attributed: every frame the plant sent reached the firmware or is a fault.
  const cmpc::sil::HostConfig hc = cmpc_fw_test::paper({"scenario.kind=sine"});
  cmpc::sil::SilOptions o = cmpc_fw_test::quiet();
  o.faults.seed = 7;
  o.faults.rate(hal::FaultKind::Drop) = 20000;
  o.faults.rate(hal::FaultKind::Corrupt) = 20000;
  o.faults.rate(hal::FaultKind::Duplicate) = 20000;
  o.faults.min_gap_frames = 10;
  const cmpc::sil::SilResult r = cmpc::sil::run_sil(hc, ControllerKind::Contingency, o);
  std::uint64_t plant_drops = 0, plant_dups = 0, plant_corrupt = 0, injected = 0;
  for (std::uint64_t n : r.bus.faults) injected += n;
  CHECK(injected > 0);
  plant_drops = r.bus.faults[static_cast<std::size_t>(hal::FaultKind::Drop)];
  plant_dups = r.bus.faults[static_cast<std::size_t>(hal::FaultKind::Duplicate)];
  plant_corrupt = r.bus.faults[static_cast<std::size_t>(hal::FaultKind::Corrupt)];
  // Frames into the firmware = plant frames - the plant's dropped ones + the plant's duplicates.
  // Faults on the firmware's own frames show on the plant's side the same way.
  const std::uint64_t sent = r.plant_bus.frames_out + r.fw_bus.frames_out;
  const std::uint64_t received = r.fw_bus.frames_in + r.plant_bus.frames_in;
  CHECK_EQUAL(sent - plant_drops + plant_dups, received);
  // Detection: every corruption by CRC, every duplicate as a repeat, on either side.
  std::uint64_t corrupted = 0, repeated = 0;
  for (const auto& e : r.fw_e2e) {
    corrupted += e.corrupted;
    repeated += e.repeated;
  }
  const std::uint64_t plant_rejected = r.plant.rx_rejected;
  CHECK_EQUAL(plant_corrupt + plant_dups, corrupted + repeated + plant_rejected);
}

namespace {
// A bus whose state the test sets: sends succeed while Active, recover() never succeeds.
class StubBus final : public hal::CanBus {
 public:
  hal::SendResult send(const hal::CanFrame&) override {
    return state_ == hal::BusState::Active ? hal::SendResult::Sent : hal::SendResult::Error;
  }
  hal::ReceiveResult receive(hal::TimestampedFrame&) override { return hal::ReceiveResult::Empty; }
  bool set_filters(const hal::CanFilter*, std::size_t) override { return true; }
  hal::BusState state() const override { return state_; }
  bool recover() override {
    ++recover_calls;
    return false;
  }
  const hal::CanBusStats& stats() const override { return stats_; }
  hal::BusState state_ = hal::BusState::Active;
  unsigned recover_calls = 0;

 private:
  hal::CanBusStats stats_{};
};
}  // namespace

// The loop's cadences without 64-bit division (a phase and a countdown): ControllerCounters on
// every counters_every-th tick, recover() on the first bus-off tick and every
// bus_recovery_every-th after it, restarting when the bus comes back.
TEST(Degradations, CountersAndRecoveryCadences) {
  cmpc::sil::HostConfig hc = cmpc_fw_test::paper({"scenario.kind=sine"});
  hc.loop.counters_every = 10;
  hc.loop.bus_recovery_every = 4;
  hal::FakeClock clock(0);
  StubBus bus;
  auto loop = std::make_unique<fw::ControlLoop<cmpc::ContingencyAxisController<double, 100, 1>>>(bus, clock, clock);
  CHECK(loop->configure(hc.loop) == fw::LoopStatus::Ok);
  loop->start_at(0);
  const std::int64_t period = loop->period_ns();
  std::int64_t k = 0;
  auto run = [&](int n) {
    for (int i = 0; i < n; ++i, ++k) {
      clock.set(k * period);
      (void)loop->step();
    }
  };
  run(25);  // loop ticks 1..25: counters on 10 and 20
  CHECK_EQUAL(2u, loop->counters().counters_sent);
  bus.state_ = hal::BusState::BusOff;
  run(9);  // bus-off ticks 0..8: recover() on 0, 4, 8
  CHECK_EQUAL(3u, bus.recover_calls);
  CHECK_EQUAL(3u, loop->counters().recovery_attempts);
  bus.state_ = hal::BusState::Active;
  run(6);  // ticks 35..40: counters on 40 only (30 was bus-off: not sent)
  CHECK_EQUAL(3u, loop->counters().counters_sent);
  bus.state_ = hal::BusState::Down;
  run(2);  // a new bus-off spell: recover() at once again
  CHECK_EQUAL(4u, bus.recover_calls);
  // Configured before start() only.
  CHECK(loop->configure(hc.loop) == fw::LoopStatus::AlreadyStarted);
}

// N = 20 (T_c = 1 s: a 50 ms period): the bus's timeouts are 3 x 50 ms, so a dropped state frame
// is a skipped counter (one frame lost), not a stale message and a resync.
TEST(Degradations, FiftyMillisecondPeriodCountsASkippedCounter) {
  const cmpc::sil::HostConfig hc = cmpc_fw_test::paper({"scenario.kind=sine", "horizon.N=20"});
  CHECK_EQUAL(50 * kMs, hc.loop.protocol.period_ns);
  cmpc::sil::SilOptions o = cmpc_fw_test::quiet();
  o.faults.seed = 11;
  o.faults.target = only(proto::Message::RobotStateX);
  o.faults.rate(hal::FaultKind::Drop) = 200000;
  o.faults.min_gap_frames = 2;
  const cmpc::sil::SilResult r = cmpc::sil::run_sil(hc, ControllerKind::Contingency, o);
  const std::uint64_t drops = r.bus.faults[static_cast<std::size_t>(hal::FaultKind::Drop)];
  const proto::E2eCounters& e = r.fw_e2e[proto::index(proto::Message::RobotStateX)];
  CHECK(drops > 2);
  CHECK_EQUAL(drops, e.lost);
  CHECK_EQUAL(drops, e.skipped);
  CHECK_EQUAL(0u, e.stale_events);
  CHECK_EQUAL(1u, e.resyncs);
  // A protocol configured for another period is refused.
  cmpc::sil::HostConfig wrong = hc;
  wrong.loop.protocol.period_ns = 10 * kMs;
  hal::FakeClock clock(0);
  StubBus bus;
  auto loop = std::make_unique<fw::ControlLoop<cmpc::ContingencyAxisController<double, 20, 1>>>(bus, clock, clock);
  CHECK(loop->configure(wrong.loop) == fw::LoopStatus::BadProtocol);
  CHECK(loop->configure(hc.loop) == fw::LoopStatus::Ok);
}

// BoundViolations counts fused accelerations outside [a_min, a_max] by more than the signal's
// resolution: the paper's sine reaches its bound, 0.22 m/s^2, exactly -- 22000 x 1e-5 =
// 0.22000000000000003 after the wire -- which core's plain comparison counts and the loop must not.
TEST(Degradations, BoundViolationsAllowTheWiresResolution) {
  const cmpc::sil::HostConfig hc = cmpc_fw_test::paper({"scenario.kind=sine"});
  const cmpc::sil::SilResult r = cmpc::sil::run_sil(hc, ControllerKind::Contingency, cmpc_fw_test::quiet());
  CHECK(r.axis_counters[0].bound_violations + r.axis_counters[1].bound_violations > 0);
  CHECK_EQUAL(0u, r.loop.bound_violations);
  // A sensor 0.01 m/s^2 off is outside by far more than 1e-5: counted.
  const cmpc::sil::HostConfig biased = cmpc_fw_test::paper({"scenario.kind=sine", "plant.bias0=0.01"});
  const cmpc::sil::SilResult b = cmpc::sil::run_sil(biased, ControllerKind::Contingency, cmpc_fw_test::quiet());
  CHECK(b.loop.bound_violations > 0);
}
