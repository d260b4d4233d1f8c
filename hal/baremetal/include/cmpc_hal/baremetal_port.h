/* The board port of the bare-metal backend: the only functions that touch registers. A board
 * fills these in (plain C, so a vendor HAL in C can implement them directly); the backend
 * (baremetal_can.hpp) turns them into CanBus and MonotonicClock, and the board's main and startup
 * call the last two. There are no defaults: an image without a port fails to link, naming each
 * missing function (scripts/cross_check.sh's port probe checks that it does).
 *
 * Every function is non-blocking and called from one thread of control (the firmware loop). */
#ifndef CMPC_HAL_BAREMETAL_PORT_H
#define CMPC_HAL_BAREMETAL_PORT_H

#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* A frame as the peripheral sees it. flags: bit 0 extended id, bit 1 remote, bit 2 error frame
 * (same values as cmpc::hal::CanFrame::Flags). */
typedef struct cmpc_port_frame {
  uint32_t id;
  uint8_t dlc;
  uint8_t flags;
  uint8_t data[8];
  int64_t rx_time_ns; /* hardware receive timestamp on the port's timer, or -1 if none */
} cmpc_port_frame;

enum cmpc_port_can_state {
  CMPC_PORT_CAN_ACTIVE = 0,
  CMPC_PORT_CAN_PASSIVE = 1,
  CMPC_PORT_CAN_BUS_OFF = 2,
  CMPC_PORT_CAN_DOWN = 3,
  CMPC_PORT_CAN_WARNING = 4 /* error-active, an error counter at 96 or more */
};

typedef struct cmpc_port_can_status {
  uint8_t state;         /* enum cmpc_port_can_state */
  uint32_t rx_overruns;  /* frames the peripheral lost, monotonic since init (wraps at 2^32) */
  uint16_t tx_errors;    /* the controller's transmit error counter (TEC), 0 if unknown */
  uint16_t rx_errors;    /* the controller's receive error counter (REC), 0 if unknown */
} cmpc_port_can_status;

/* Starts the peripheral at `bitrate` bit/s. 0 on success, negative on failure. */
int cmpc_port_can_init(uint32_t bitrate);
/* Queues one frame: 1 queued, 0 no free mailbox (try later), negative error. */
int cmpc_port_can_tx(const cmpc_port_frame* frame);
/* Takes the oldest received frame: 1 frame written, 0 none pending, negative error. */
int cmpc_port_can_rx(cmpc_port_frame* frame);
/* Acceptance filter `index` (0..7): pass when (id & mask) == (filter_id & mask) and the width
 * matches. count 0 (cmpc_port_can_filters_clear) accepts everything. 0 on success. */
int cmpc_port_can_set_filter(uint8_t index, uint32_t id, uint32_t mask, uint8_t extended);
int cmpc_port_can_filters_clear(void);
void cmpc_port_can_get_status(cmpc_port_can_status* status);
/* Requests bus-off recovery (the 128 x 11 recessive bits are the peripheral's job). 0 when the
 * request was accepted; the state says when the bus is back. */
int cmpc_port_can_restart(void);

/* A free-running monotonic timer in nanoseconds (extended to 64 bits by the port). */
int64_t cmpc_port_timer_now_ns(void);
/* Waits a little (e.g. WFI until the next timer tick); may return at once. */
void cmpc_port_idle(void);

/* Feeds the board's hardware watchdog; the board's main calls it after every completed tick, so a
 * hung or overrunning loop resets the board. */
void cmpc_port_watchdog_kick(void);
/* A fault (an exception, main returning, a loop that refused its configuration): the board stops
 * driving its outputs and resets or halts. Never returns. */
void cmpc_port_fault(void) __attribute__((noreturn));

#ifdef __cplusplus
}
#endif

#endif /* CMPC_HAL_BAREMETAL_PORT_H */
