// What the two bare-metal images (main.cpp: core's controllers, loop_main.cpp: the firmware loop)
// print alike through semihosting: one CSV line per tick and axis, and main's sequence around the
// runs (precision, calibration, the CSV header, sine and random with C1 then C2, the exit status).
#pragma once
#include <cstdint>

#include "cmpc_bm/semihosting.hpp"
#include "cmpc_bm/systick.hpp"
#include "cmpc_bm/target_scenario.hpp"

namespace cmpc::bm {

// `scenario,t,axis,controller,zmp,feasible,instructions` for axis 0 (x) or 1 (y).
inline void put_tick_line(ConsoleOut& out, Scenario scenario, double t, int axis, const char* controller, double zmp,
                          bool feasible, std::uint32_t instructions) {
  out.put(to_string(scenario));
  out.put(',');
  out.put_double(t);
  out.put(axis == 0 ? ",x," : ",y,");
  out.put(controller);
  out.put(',');
  out.put_double(zmp);
  out.put(feasible ? ",1," : ",0,");
  out.put_uint(instructions);
  out.put('\n');
}

// An image's main: `run(scenario, c1)` runs one scenario with C1 (c1 true) or C2 and returns 0 or
// the image's exit status; the first non-zero one ends the sequence. `banner` (or null): extra
// '#' lines after the precision. Exit status 4: the SysTick calibration failed.
template <typename Run>
int run_image(ConsoleOut& out, bool double_precision, const char* banner, Run run) {
  systick_start();
  out.put(double_precision ? "# precision,double\n" : "# precision,float\n");
  if (banner != nullptr) out.put(banner);
  const bool calibrated = systick_calibrate(out);
  out.put("scenario,t,axis,controller,zmp,feasible,instructions\n");
  int status = calibrated ? 0 : 4;
  for (Scenario s : {Scenario::Sine, Scenario::Random}) {
    if (status == 0) status = run(s, true);
    if (status == 0) status = run(s, false);
  }
  out.put("# exit_status,");
  out.put_int(status);
  out.put('\n');
  out.flush();
  return status;
}

}  // namespace cmpc::bm
