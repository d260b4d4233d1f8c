// The board port of hal/baremetal for the MPS2 images under QEMU, which have no CAN peripheral: a
// software wire between the firmware loop (through BareMetalCanBus) and the on-target plant node
// (include/cmpc_bm/loopback_port.hpp), and a timer that is the lock-step schedule's virtual time.
#include "cmpc_bm/loopback_port.hpp"

#include "cmpc_hal/baremetal_port.h"

namespace cmpc::bm {

namespace {

// One direction of the wire: a bounded FIFO (a CAN controller's receive FIFO). A period's traffic
// is at most 4 frames each way (plant: heartbeat, RobotStateX/Y, one accelerometer; loop: setpoint,
// status, diagnostics page, the counters every 10th period) and each end drains it every period:
// 8 frames hold two periods' worth. A frame that finds the FIFO full is lost and counted (the
// loop's rx overruns, or a send failure that the image's comparison with the host would show).
// 24 B a frame, both directions in the image's RAM budget (32 frames until issue 18).
struct Fifo {
  static constexpr int kDepth = 8;
  cmpc_port_frame slot[kDepth];
  int head = 0, count = 0;
  std::uint32_t overruns = 0;

  bool push(const cmpc_port_frame& f) {
    if (count == kDepth) {
      ++overruns;
      return false;
    }
    slot[(head + count) % kDepth] = f;
    ++count;
    return true;
  }
  bool pop(cmpc_port_frame& f) {
    if (count == 0) return false;
    f = slot[head];
    head = (head + 1) % kDepth;
    --count;
    return true;
  }
};

Fifo to_loop, to_plant;
std::int64_t now_ns = 0;
bool can_up = false;

}  // namespace

void loopback_set_time(std::int64_t t_ns) { now_ns = t_ns; }

bool plant_send(const hal::CanFrame& f) {
  cmpc_port_frame p{};
  p.id = f.id;
  p.dlc = f.dlc;
  p.flags = f.flags;
  for (int i = 0; i < 8; ++i) p.data[i] = f.data[i];
  p.rx_time_ns = now_ns;
  return to_loop.push(p);
}

bool plant_receive(hal::TimestampedFrame& out) {
  cmpc_port_frame p;
  if (!to_plant.pop(p)) return false;
  out.frame.id = p.id;
  out.frame.dlc = p.dlc;
  out.frame.flags = p.flags;
  for (int i = 0; i < 8; ++i) out.frame.data[i] = p.data[i];
  out.rx_time_ns = p.rx_time_ns;
  return true;
}

}  // namespace cmpc::bm

extern "C" {

int cmpc_port_can_init(uint32_t) {
  cmpc::bm::can_up = true;
  return 0;
}
int cmpc_port_can_tx(const cmpc_port_frame* frame) {
  if (!cmpc::bm::can_up) return -1;
  cmpc_port_frame f = *frame;
  f.rx_time_ns = cmpc::bm::now_ns;
  return cmpc::bm::to_plant.push(f) ? 1 : 0;
}
int cmpc_port_can_rx(cmpc_port_frame* frame) { return cmpc::bm::to_loop.pop(*frame) ? 1 : 0; }
int cmpc_port_can_set_filter(uint8_t, uint32_t, uint32_t, uint8_t) { return 0; }
int cmpc_port_can_filters_clear(void) { return 0; }
void cmpc_port_can_get_status(cmpc_port_can_status* status) {
  status->state = cmpc::bm::can_up ? CMPC_PORT_CAN_ACTIVE : CMPC_PORT_CAN_DOWN;
  status->rx_overruns = cmpc::bm::to_loop.overruns;
}
int cmpc_port_can_restart(void) { return 0; }
int64_t cmpc_port_timer_now_ns(void) { return cmpc::bm::now_ns; }
// Lock-step: nothing else moves time, so an idle wait jumps ahead (1 us) instead of spinning.
void cmpc_port_idle(void) { cmpc::bm::now_ns += 1000; }

}  // extern "C"
