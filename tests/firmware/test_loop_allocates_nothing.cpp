// After start-up the loop allocates nothing: whole sine-run ticks of the firmware loop (drain,
// decode, fusion, both axes at N = 100, encode, send) over the in-memory bus, with the plant
// node's publishing and integration in the same guarded region, watched by Eigen's run-time
// switch and the process-wide malloc count of tests/core's allocation counter.
#include "eigen_heap_guard.hpp"  // first: it configures Eigen

#include <memory>

#include "cmpc_fw/control_loop.hpp"
#include "cmpc_hal/fake_clock.hpp"
#include "cmpc_hal/memory_bus.hpp"
#include "cmpc_sil/plant_node.hpp"
#include "fw_test_support.hpp"

#include <CppUTest/TestHarness.h>
// After TestHarness.h, which it needs.
#include <CppUTest/MemoryLeakWarningPlugin.h>

namespace {

template <typename Controller>
void check(const char* scenario) {
  const cmpc::sil::HostConfig hc = cmpc_fw_test::paper({std::string("scenario.kind=") + scenario,
                                                        "firmware.accel_sources=3", "plant.accel_count=3"});
  cmpc::hal::FakeClock clock(0);
  cmpc::hal::FaultConfig faults;
  faults.rate(cmpc::hal::FaultKind::Corrupt) = 20000;  // the error paths too
  faults.rate(cmpc::hal::FaultKind::Drop) = 20000;
  auto bus = std::make_unique<cmpc::hal::MemoryBus>(clock, 2, faults);
  auto loop = std::make_unique<cmpc::fw::ControlLoop<Controller>>(bus->node(0), clock, clock);
  CHECK(loop->configure(hc.loop) == cmpc::fw::LoopStatus::Ok);
  cmpc::sil::PlantNode plant(hc, bus->node(1));
  loop->start_at(0);
  const std::int64_t period = loop->period_ns();
  unsigned long allocations = 0;
  {
    cmpc_test::HeapGuard guard;
    for (std::int64_t k = 0; k < 130; ++k) {
      clock.set(k * period);
      plant.publish(k);
      loop->step();
      plant.consume(clock.now_ns());
      plant.advance(k);
    }
    allocations = guard.stop();
  }
  CHECK(cmpc_test::allocation_counter_installed());
  LONGS_EQUAL(0, allocations);
  LONGS_EQUAL(0, cmpc_test::eigen_asserts_seen());
  CHECK_EQUAL(130u, loop->counters().ticks);
  CHECK(loop->counters().frames_rejected > 0);
}

}  // namespace

TEST_GROUP(LoopAllocatesNothing){
  // Host code (config loader statics) that CppUTest would report as leaks; LeakSanitizer checks.
  void setup() override { MemoryLeakWarningPlugin::saveAndDisableNewDeleteOverloads(); }
  void teardown() override { MemoryLeakWarningPlugin::restoreNewDeleteOverloads(); }
};

TEST(LoopAllocatesNothing, C1Sine) { check<cmpc::ContingencyAxisController<double, 100, 1>>("sine"); }
TEST(LoopAllocatesNothing, C2Random) { check<cmpc::RegularAxisController<double, 100>>("random"); }
