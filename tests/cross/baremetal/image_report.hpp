// What the two bare-metal test images (core_image_main.cpp: core's controllers, loop_image_main.cpp:
// the firmware loop) print alike through semihosting: one CSV line per tick and axis, and main's
// sequence around the runs (precision, calibration, the CSV header, sine and random with C1 then
// C2, the exit status), then the stack's high-water mark and the emulator's exit.
#pragma once
#include <cstdint>

#include "cmpc_bm/semihosting.hpp"
#include "cmpc_bm/systick.hpp"
#include "cmpc_bm/stack_paint.hpp"
#include "cmpc_tools/surface_profile.hpp"

namespace cmpc::bm {

// The two scenarios of the study the images run, with the simulator's defaults (the paper's).
enum class Scenario { Sine, Random };
inline const char* to_string(Scenario s) { return s == Scenario::Sine ? "sine" : "random"; }
inline tools::ScenarioConfig scenario_config(Scenario s) {
  tools::ScenarioConfig c;
  c.kind = s == Scenario::Sine ? tools::ScenarioKind::Sine : tools::ScenarioKind::Random;
  return c;
}
// A run's profile: random knots for the paper's run (1.3 s + the 1 s look-ahead from the 0.3 s
// start, 0.1 s apart: ceil(2.0 / 0.1) + 2 = 22, 23 if the span's rounding lands above 20 knot
// steps), sized to that with one spare: this is the test harness's storage, not the firmware's,
// and each byte of it counts against the loop image's RAM budget. A scenario needing more is
// refused by FixedSurfaceMotion::configure (the images exit 5), never truncated.
using TargetSurfaceMotion = tools::FixedSurfaceMotion<24>;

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
[[noreturn]] void run_image(ConsoleOut& out, bool double_precision, const char* banner, Run run) {
  paint_stack();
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
  report_stack_high_water();
  semihost_exit(status);
}

}  // namespace cmpc::bm
