// The bare-metal closed-loop test image: core's controllers (C1 and C2, N = 100, both axes in
// lock-step, as a walking robot runs them) against the simulator's RK4 plant and scenarios
// (tools/common's lip_plant.hpp and surface_profile.hpp: the host's code) on the paper's sine and
// random scenarios (tools/common's paper_setup.hpp: the simulator's defaults), all on the target.
// Output, through semihosting, is CSV: `scenario,t,axis,controller,zmp,feasible,instructions`, one
// line per tick and axis, `instructions` counting that axis's controller tick (SysTick under
// -icount shift=0). Lines starting with '#' carry the calibration and memory figures. Exit status
// 0: every run completed; 2: core refused the configuration; 3: a tick returned a Status; 4: the
// SysTick calibration failed; 5: scenario storage too small.
#include <cstdint>
#include <new>

#include "cmpc/axis_controller.hpp"
#include "cmpc_bm/semihosting.hpp"
#include "cmpc_bm/systick.hpp"
#include "cmpc_tools/lip_plant.hpp"
#include "cmpc_tools/paper_setup.hpp"
#include "image_report.hpp"

#ifndef CMPC_BM_REAL
#define CMPC_BM_REAL double
#endif

namespace {

using Real = CMPC_BM_REAL;
namespace paper = cmpc::tools::paper;
constexpr int kN = paper::kN;

using C1 = cmpc::ContingencyAxisController<Real, kN, 1>;
using C2 = cmpc::RegularAxisController<Real, kN>;

template <typename Ctrl>
struct AxisPair {
  Ctrl axis[2];
};

// One run uses one controller kind for both axes; the two kinds share this storage in turn.
constexpr std::size_t kStorage = sizeof(AxisPair<C1>) > sizeof(AxisPair<C2>) ? sizeof(AxisPair<C1>) : sizeof(AxisPair<C2>);
alignas(16) unsigned char controller_storage[kStorage];

cmpc::bm::ConsoleOut out;

// The simulator's parameters for one axis (tools/sim's axis_params with its defaults): core's
// model, the paper's horizon and weights, the scenario's own bound.
cmpc::AxisControllerParams<Real> params_for(cmpc::Axis axis, double bound) {
  const int a = axis == cmpc::Axis::X ? 0 : 1;
  cmpc::AxisControllerParams<Real> p;
  p.horizon_time = Real(paper::kHorizonTime);
  p.tail = cmpc::TailMode::Hold;
  p.w_prev = Real(0);
  p.rho_scale = Real(paper::kRhoScale);
  p.bounds.a_min = static_cast<Real>(-bound);
  p.bounds.a_max = static_cast<Real>(bound);
  p.bounds.j_min = static_cast<Real>(-paper::kJerkBound[a]);
  p.bounds.j_max = static_cast<Real>(paper::kJerkBound[a]);
  return p;
}

template <typename Ctrl>
int run(cmpc::bm::Scenario scenario, const char* controller) {
  const cmpc::GaitParams<Real> gait{};
  // The run's length in double from the double defaults, as the host computes it.
  const cmpc::GaitParams<double> gait_d{};
  const double run_time = gait_d.T_init + gait_d.steps * (gait_d.T_ss + gait_d.T_ds);
  const double dt = paper::kHorizonTime / kN;
  const auto ticks = static_cast<std::int64_t>(__builtin_llround(run_time / dt));

  cmpc::bm::TargetSurfaceMotion motion[2];
  auto* pair = new (controller_storage) AxisPair<Ctrl>();
  for (int a = 0; a < 2; ++a) {
    const auto axis = static_cast<cmpc::Axis>(a);
    if (!motion[a].configure(cmpc::bm::scenario_config(scenario), axis, run_time + paper::kHorizonTime)) return 5;
    if (pair->axis[a].configure(params_for(axis, motion[a].bound()), gait, axis) != cmpc::Status::Ok) return 2;
  }
  // The plant's omega in double, as the simulator's (its controller is double).
  cmpc::LipModel<double> lip;
  if (lip.configure(cmpc::LipParams<double>{}) != cmpc::Status::Ok) return 2;
  const double omega = lip.omega();

  cmpc::tools::PlantState x[2];
  for (std::int64_t k = 0; k < ticks; ++k) {
    const double t = static_cast<double>(k) * dt;
    for (int a = 0; a < 2; ++a) {
      cmpc::AxisMeasurement<Real> m;
      m.com = static_cast<Real>(x[a].com);
      m.com_vel = static_cast<Real>(x[a].com_vel);
      m.surface_acc = static_cast<Real>(motion[a].acceleration(t));
      cmpc::AxisTickOutput<Real> o;
      const std::uint32_t start = cmpc::bm::systick_now();
      const cmpc::Status s = pair->axis[a].tick(k, m, o);
      const std::uint32_t stop = cmpc::bm::systick_now();
      if (s != cmpc::Status::Ok) return 3;
      const double zmp = static_cast<double>(o.zmp);
      cmpc::bm::put_tick_line(out, scenario, t, a, controller, zmp, o.feasible(),
                              cmpc::bm::systick_elapsed(start, stop) * cmpc::bm::kInstructionsPerCount);
      x[a] = cmpc::tools::integrate_tick(x[a], zmp, t, dt, paper::kSubsteps, omega, motion[a]);
    }
  }
  pair->~AxisPair<Ctrl>();
  return 0;
}

}  // namespace

int main() {
  cmpc::bm::run_image(out, sizeof(Real) == 8, nullptr, [](cmpc::bm::Scenario s, bool c1) {
    return c1 ? run<C1>(s, "c1") : run<C2>(s, "c2");
  });
}
