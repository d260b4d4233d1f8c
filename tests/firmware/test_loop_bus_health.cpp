// The loop and its bus's health (issue 23, SocketCAN; review S2, S3): the loop installs the
// protocol's receive filters at start, so a foreign node's frames never reach it; a bus that
// refuses them is reported and changes nothing else; an error-warning or error-passive controller
// keeps the walk going (frames still go out, no bus fault), while bus-off and down are flagged
// with recovery attempts, and the walk resumes when the bus is back.
#include <cstdint>
#include <memory>

#include "cmpc_fw/control_loop.hpp"
#include "cmpc_hal/fake_clock.hpp"
#include "cmpc_hal/memory_bus.hpp"
#include "cmpc_hal/protocol_filters.hpp"
#include "fw_test_support.hpp"

#include <CppUTest/TestHarness.h>

#include <CppUTest/MemoryLeakWarningPlugin.h>

namespace fw = cmpc::fw;
namespace hal = cmpc::hal;
namespace proto = cmpc::proto;
using Controller = cmpc::ContingencyAxisController<double, 100, 1>;

namespace {

// A bus whose state the test sets and which keeps the filters it is given.
class RecordingBus final : public hal::CanBus {
 public:
  hal::SendResult send(const hal::CanFrame&) override {
    if (!hal::on_bus(state_)) return hal::SendResult::Error;
    ++sent;
    return hal::SendResult::Sent;
  }
  hal::ReceiveResult receive(hal::TimestampedFrame&) override { return hal::ReceiveResult::Empty; }
  bool set_filters(const hal::CanFilter* f, std::size_t n) override {
    if (refuse_filters || n > kMaxFilters) return false;
    for (std::size_t i = 0; i < n; ++i) filters[i] = f[i];
    filter_count = n;
    return true;
  }
  hal::BusState state() const override { return state_; }
  bool recover() override {
    ++recover_calls;
    if (!recover_succeeds) return false;
    state_ = hal::BusState::Active;
    return true;
  }
  const hal::CanBusStats& stats() const override { return stats_; }

  hal::BusState state_ = hal::BusState::Active;
  hal::CanFilter filters[kMaxFilters] = {};
  std::size_t filter_count = 0;
  bool refuse_filters = false;
  bool recover_succeeds = false;
  unsigned recover_calls = 0;
  unsigned sent = 0;

 private:
  hal::CanBusStats stats_{};
};

hal::CanFrame foreign(std::uint32_t id, std::uint8_t flags = 0) {
  hal::CanFrame f;
  f.id = id;
  f.dlc = 8;
  f.flags = flags;
  return f;
}

}  // namespace

TEST_GROUP(LoopBusHealth){
  void setup() override { MemoryLeakWarningPlugin::saveAndDisableNewDeleteOverloads(); }
  void teardown() override { MemoryLeakWarningPlugin::restoreNewDeleteOverloads(); }
};

TEST(LoopBusHealth, StartInstallsTheProtocolsFiltersForTheController) {
  cmpc::sil::HostConfig hc = cmpc_fw_test::paper({"scenario.kind=sine"});
  hal::FakeClock clock(0);
  RecordingBus bus;
  auto loop = std::make_unique<fw::ControlLoop<Controller>>(bus, clock, clock);
  CHECK(loop->configure(hc.loop) == fw::LoopStatus::Ok);
  CHECK_FALSE(loop->filters_installed());  // not before start
  loop->start_at(0);
  CHECK_TRUE(loop->filters_installed());
  hal::CanFilter expected[hal::CanBus::kMaxFilters];
  std::size_t n = 0;
  CHECK_TRUE(proto::receive_filters(hc.loop.protocol, proto::kControllerNode, expected, hal::CanBus::kMaxFilters, n));
  UNSIGNED_LONGS_EQUAL(n, bus.filter_count);
  for (std::size_t i = 0; i < n; ++i) {
    UNSIGNED_LONGS_EQUAL(expected[i].id, bus.filters[i].id);
    UNSIGNED_LONGS_EQUAL(expected[i].mask, bus.filters[i].mask);
    CHECK_FALSE(bus.filters[i].extended);
  }
  // A bus that refuses them: reported, and the loop runs as before (the decoder drops strangers).
  RecordingBus refusing;
  refusing.refuse_filters = true;
  auto loop2 = std::make_unique<fw::ControlLoop<Controller>>(refusing, clock, clock);
  CHECK(loop2->configure(hc.loop) == fw::LoopStatus::Ok);
  loop2->start_at(0);
  CHECK_FALSE(loop2->filters_installed());
  (void)loop2->step();
  CHECK(refusing.sent > 0);
}

TEST(LoopBusHealth, AForeignNodesFramesNeverReachTheLoop) {
  cmpc::sil::HostConfig hc = cmpc_fw_test::paper({"scenario.kind=sine"});
  hal::FakeClock clock(0);
  hal::MemoryBus bus(clock, 2);
  auto loop = std::make_unique<fw::ControlLoop<Controller>>(bus.node(0), clock, clock);
  CHECK(loop->configure(hc.loop) == fw::LoopStatus::Ok);
  loop->start_at(0);
  // Another node's traffic: identifiers next to the protocol's, the controller's own outputs, and
  // an extended frame carrying a protocol identifier.
  const std::uint32_t base = hc.loop.protocol.base_id;
  const hal::CanFrame strangers[] = {foreign(base + 0x02), foreign(base + 0x0A), foreign(base + 0x15),
                                     foreign(base + 0x20), foreign(base + 0x28), foreign(0x555),
                                     foreign(base + 0x08, hal::CanFrame::kExtended)};
  for (const hal::CanFrame& f : strangers) CHECK(bus.node(1).send(f) == hal::SendResult::Sent);
  (void)loop->step();
  UNSIGNED_LONGS_EQUAL(0, loop->counters().frames_received);
  UNSIGNED_LONGS_EQUAL(0, loop->counters().frames_rejected);
  UNSIGNED_LONGS_EQUAL(0, bus.node(0).stats().frames_in);
}

TEST(LoopBusHealth, WarningAndPassiveKeepTheWalkGoingBusOffIsFlaggedAndRecovered) {
  cmpc::sil::HostConfig hc = cmpc_fw_test::paper({"scenario.kind=sine"});
  hc.loop.bus_recovery_every = 2;
  hal::FakeClock clock(0);
  RecordingBus bus;
  auto loop = std::make_unique<fw::ControlLoop<Controller>>(bus, clock, clock);
  CHECK(loop->configure(hc.loop) == fw::LoopStatus::Ok);
  loop->start_at(0);
  const std::int64_t period = loop->period_ns();
  std::int64_t k = 0;
  auto tick = [&]() -> const fw::TickReport& {
    clock.set(k++ * period);
    return loop->step();
  };
  for (hal::BusState s : {hal::BusState::Warning, hal::BusState::Passive}) {
    bus.state_ = s;
    const unsigned before = bus.sent;
    const fw::TickReport& r = tick();
    CHECK_FALSE((r.flags & fw::kFaultBusOff) != 0);
    CHECK_FALSE((r.flags & fw::kFaultSendFailed) != 0);
    CHECK(bus.sent > before);  // the status frame (and setpoints once walking) still go out
    UNSIGNED_LONGS_EQUAL(0, bus.recover_calls);
  }
  bus.state_ = hal::BusState::BusOff;
  for (int i = 0; i < 3; ++i) {
    const fw::TickReport& r = tick();
    CHECK_TRUE((r.flags & fw::kFaultBusOff) != 0);
    CHECK_FALSE(r.setpoint_sent);
  }
  UNSIGNED_LONGS_EQUAL(2, bus.recover_calls);  // bus-off ticks 0 and 2
  UNSIGNED_LONGS_EQUAL(0, loop->counters().recoveries);
  bus.recover_succeeds = true;
  (void)tick();  // bus-off tick 3: no attempt
  const fw::TickReport& back = tick();  // tick 4: recover() succeeds, the tick's frames go out
  UNSIGNED_LONGS_EQUAL(3, bus.recover_calls);
  UNSIGNED_LONGS_EQUAL(1, loop->counters().recoveries);
  CHECK_TRUE(bus.state_ == hal::BusState::Active);
  CHECK_TRUE((back.flags & fw::kFaultBusOff) != 0);  // the tick that recovered says it was off
  const fw::TickReport& after = tick();
  CHECK_FALSE((after.flags & fw::kFaultBusOff) != 0);
}
