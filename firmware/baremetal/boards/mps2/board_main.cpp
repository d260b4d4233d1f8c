// The MPS2 board firmware: the loop (cmpc::fw::ControlLoop, C1 with N and the settings of
// board_config.hpp) on the bare-metal HAL over this board's port, the watchdog kicked after every
// completed tick. No plant, no semihosting, no heap: what a robot's controller board runs. The
// controller is double on the Cortex-M7 and float on the Cortex-M4F (CMPC_BM_REAL). It never
// returns; a loop that refuses its configuration is a fault (the port resets the board).
#include <cstdint>
#include <new>

#include "board_config.hpp"
#include "cmpc/axis_controller.hpp"
#include "cmpc_fw/control_loop.hpp"
#include "cmpc_hal/baremetal_can.hpp"
#include "cmpc_hal/baremetal_port.h"
#include "mps2_board.hpp"

#ifndef CMPC_BM_REAL
#define CMPC_BM_REAL double
#endif

namespace {

using Real = CMPC_BM_REAL;
constexpr const cmpc::fw::RobotConfig& kConfig = cmpc::board::kBoardConfig;
static_assert(kConfig.horizon.kind == cmpc::ControllerKind::Contingency, "this image runs C1");
using Controller = cmpc::ContingencyAxisController<Real, kConfig.horizon.N, 1>;
static_assert(cmpc::fw::check_robot_config_for(kConfig, cmpc::ControllerKind::Contingency, Controller::kHorizon, 1).ok(),
              "the board's configuration does not match the controller it is built with");

// The watchdog resets the board after 2 x this without a completed tick (10 periods at 100 Hz).
constexpr std::uint32_t kWatchdogMs = 50;

struct Node {
  cmpc::hal::BareMetalCanBus bus;
  cmpc::hal::BareMetalClock clock;
  // The target histogram (compute_stats.hpp): the host one alone is 80 KB.
  cmpc::fw::ControlLoop<Controller, cmpc::fw::TargetComputeStats> loop{bus, clock, clock};
};
// Placement-constructed in main: no static constructor, all memory in .bss.
alignas(16) unsigned char node_storage[sizeof(Node)];

}  // namespace

int main() {
  cmpc::board::board_init(kWatchdogMs);
  Node* node = new (node_storage) Node();
  // A bus that does not open is not fatal: the loop reports bus-off and keeps trying to recover.
  (void)node->bus.open(kConfig.bus.bitrate);
  if (node->loop.configure(cmpc::fw::to_loop_settings<Real>(kConfig)) != cmpc::fw::LoopStatus::Ok) cmpc_port_fault();
  node->loop.start();
  for (;;) {
    node->loop.step();
    cmpc_port_watchdog_kick();
  }
}
