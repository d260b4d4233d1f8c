// Weak defaults of the board port: the interface is Down and the timer reads 0. A board port
// defines the same functions (strong symbols) and replaces these at link time.
#include "cmpc_hal/baremetal_port.h"

#define CMPC_WEAK __attribute__((weak))

extern "C" {

CMPC_WEAK int cmpc_port_can_init(uint32_t) { return -1; }
CMPC_WEAK int cmpc_port_can_tx(const cmpc_port_frame*) { return -1; }
CMPC_WEAK int cmpc_port_can_rx(cmpc_port_frame*) { return 0; }
CMPC_WEAK int cmpc_port_can_set_filter(uint8_t, uint32_t, uint32_t, uint8_t) { return -1; }
CMPC_WEAK int cmpc_port_can_filters_clear(void) { return -1; }
CMPC_WEAK void cmpc_port_can_get_status(cmpc_port_can_status* status) {
  status->state = CMPC_PORT_CAN_DOWN;
  status->rx_overruns = 0;
}
CMPC_WEAK int cmpc_port_can_restart(void) { return -1; }
CMPC_WEAK int64_t cmpc_port_timer_now_ns(void) { return 0; }
CMPC_WEAK void cmpc_port_idle(void) {}

}  // extern "C"
