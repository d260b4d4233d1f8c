// The bare-metal firmware-loop test image: the firmware loop (firmware/, cmpc::fw::ControlLoop,
// configured through the firmware's RobotConfig) on the bare-metal HAL (hal/baremetal,
// BareMetalCanBus and BareMetalClock over loopback_port.cpp) driving an on-target plant node (the
// simulator's RK4 plant and scenarios, tools/common) over the CAN protocol (hal/protocol), in
// lock-step on virtual time, for the paper's sine and random scenarios with C1 and C2 (N = 100,
// both axes; the controllers in CMPC_BM_REAL: double on the Cortex-M7, float on the Cortex-M4F; the
// plant and the protocol in double). Output through semihosting:
// `scenario,t,axis,controller,zmp,feasible,instructions`, zmp the setpoint the plant received and
// `instructions` the loop's whole tick (drain, decode, fuse, both axes, encode, send) on the
// x line, 0 on the y line. Exit status as core_image_main.cpp's, and 6: the loop refused its
// settings.
#include <cstdint>
#include <new>
#include <type_traits>

#include "cmpc/axis_controller.hpp"
#include "cmpc/footstep_queue.hpp"
#include "cmpc_bm/loopback_port.hpp"
#include "cmpc_bm/semihosting.hpp"
#include "cmpc_bm/systick.hpp"
#include "cmpc_fw/control_loop.hpp"
#include "cmpc_fw/robot_config.hpp"
#include "cmpc_hal/baremetal_can.hpp"
#include "cmpc_hal/can_protocol.hpp"
#include "cmpc_hal/plan_assembler.hpp"
#include "cmpc_tools/lip_plant.hpp"
#include "cmpc_tools/plant_link.hpp"
#include "cmpc_tools/paper_setup.hpp"
#include "image_report.hpp"

namespace {

namespace paper = cmpc::tools::paper;
constexpr int kN = paper::kN;

#ifndef CMPC_BM_REAL
#define CMPC_BM_REAL double
#endif
using Real = CMPC_BM_REAL;
using C1 = cmpc::ContingencyAxisController<Real, kN, 1>;
using C2 = cmpc::RegularAxisController<Real, kN>;

cmpc::bm::ConsoleOut out;

// Instructions executed so far, in "ns" (one per instruction under -icount shift=0): SysTick
// counts extended to 64 bits. Read at least once per 2^24 counts (671 M instructions).
class InstructionClock final : public cmpc::hal::MonotonicClock {
 public:
  std::int64_t now_ns() const override {
    const std::uint32_t v = cmpc::bm::systick_now();
    total_ += cmpc::bm::systick_elapsed(last_, v);
    last_ = v;
    return static_cast<std::int64_t>(total_ * cmpc::bm::kInstructionsPerCount);
  }
  bool sleep_until(std::int64_t) override { return true; }  // measures only

 private:
  mutable std::uint32_t last_ = cmpc::bm::systick_now();
  mutable std::uint64_t total_ = 0;
};

// The plant node on the target: publishes both axes' state and the surface acceleration at t_k,
// applies the latest setpoint over [t_k, t_k + dt) (tools/sil's PlantNode without its noise: the
// same protocol end, tools/common's PlantLink, and the host's plant and scenario, in fixed storage).
class TargetPlant {
 public:
  bool configure(cmpc::bm::Scenario s, double horizon_end, const cmpc::proto::ProtocolConfig& protocol) {
    const cmpc::tools::ScenarioConfig scenario = cmpc::bm::scenario_config(s);
    link_.reset(protocol);
    cmpc::LipModel<double> lip;
    if (lip.configure(cmpc::LipParams<double>{}) != cmpc::Status::Ok) return false;
    omega_ = lip.omega();
    for (int a = 0; a < 2; ++a) {
      if (!motion_[a].configure(scenario, static_cast<cmpc::Axis>(a), horizon_end)) return false;
      x_[a] = cmpc::tools::PlantState{};
    }
    return true;
  }
  const cmpc::bm::TargetSurfaceMotion& motion(int a) const { return motion_[a]; }

  // The supervisor's heartbeat first (the plant node doubles as the supervisor: the walk starts
  // at tick 0, when the heartbeat, the state and the acceleration arrive together). False when a
  // frame could not be encoded or sent.
  bool publish(std::int64_t k) {
    const double t = static_cast<double>(k) * dt_;
    const cmpc::tools::PlantLinkCounters before = link_.counters();
    const double com[2] = {x_[0].com, x_[1].com};
    const double vel[2] = {x_[0].com_vel, x_[1].com_vel};
    link_.send_heartbeat(true);
    link_.send_states(com, vel);
    link_.send_accel(0, motion_[0].acceleration(t), motion_[1].acceleration(t));
    const cmpc::tools::PlantLinkCounters& after = link_.counters();
    return after.encode_failures == before.encode_failures && after.send_failures == before.send_failures;
  }
  bool consume(std::int64_t now_ns) { return link_.consume(now_ns); }
  void advance(std::int64_t k) {
    const double t = static_cast<double>(k) * dt_;
    for (int a = 0; a < 2; ++a)
      x_[a] = cmpc::tools::integrate_tick(x_[a], link_.zmp(a), t, dt_, paper::kSubsteps, omega_, motion_[a]);
  }
  double applied_zmp(int a) const { return link_.zmp(a); }

 private:
  cmpc::bm::PlantEndBus bus_;
  cmpc::tools::PlantLink link_{cmpc::proto::ProtocolConfig{}, bus_};
  cmpc::bm::TargetSurfaceMotion motion_[2];
  cmpc::tools::PlantState x_[2];
  double dt_ = paper::kHorizonTime / kN, omega_ = 1.0;
};

// The firmware's configuration of the study's run: the firmware's defaults (core's model and
// gait), the paper's horizon and weights, the scenario's own bounds (what tools/sil's
// to_robot_config makes of the simulator's defaults), and setpoints from the start (no
// supervisor on this rig).
cmpc::fw::RobotConfig study_config(const TargetPlant& p, cmpc::ControllerKind kind) {
  cmpc::fw::RobotConfig c{};
  c.horizon.kind = kind;
  c.horizon.N = kN;
  c.horizon.T_c = paper::kHorizonTime;
  c.horizon.fallback_weight = paper::kRhoScale;
  for (int a = 0; a < 2; ++a)
    c.bounds[a] = {-p.motion(a).bound(), p.motion(a).bound(), -paper::kJerkBound[a], paper::kJerkBound[a]};
  c.safety.start_enabled = true;
  return c;
}

template <typename Controller>
struct Node {
  cmpc::hal::BareMetalCanBus bus;
  cmpc::hal::BareMetalClock clock;
  InstructionClock timing;
  // The target histogram (compute_stats.hpp): the host one alone is 80 KB.
  cmpc::fw::ControlLoop<Controller, cmpc::fw::TargetComputeStats> loop{bus, clock, timing};
};

// One run's objects: the loop (with both axes' controllers) and the plant; the two controller
// kinds share this storage in turn.
constexpr std::size_t kStorage = sizeof(Node<C1>) > sizeof(Node<C2>) ? sizeof(Node<C1>) : sizeof(Node<C2>);
alignas(16) unsigned char node_storage[kStorage];
TargetPlant plant;

// A tick's two CSV lines: the setpoint the plant received, the loop's whole tick on the x line.
// Out of line: inlined into run(), the M4F build keeps one more register there (+8 B of stack).
[[gnu::noinline]] void put_tick_lines(cmpc::bm::Scenario scenario, double t, const char* controller,
                                      const cmpc::fw::TickReport& rep) {
  for (int a = 0; a < 2; ++a)
    cmpc::bm::put_tick_line(out, scenario, t, a, controller, plant.applied_zmp(a),
                            rep.ran[a] && rep.outcome[a] == cmpc::TickOutcome::HardSolved,
                            a == 0 ? static_cast<std::uint32_t>(rep.compute_ns) : 0u);
}

// The study's walk (core's default gait), s, and its ticks.
double study_run_time() {
  const cmpc::GaitParams<double> gait{};
  return gait.T_init + gait.steps * (gait.T_ss + gait.T_ds);
}
constexpr double kDt = paper::kHorizonTime / kN;

// The run's node in node_storage, its loop configured from the study's RobotConfig (checked as the
// firmware checks it); nullptr when refused. Out of line, as study_settings()
// and run_ticks(): the RobotConfig (376 B) lives in study_settings()'s frame only, the
// LoopSettings (416 B) in start_node()'s, the ticks' objects in run_ticks()'s, so that configure()'s
// deepest path (the images' deepest) stacks on none but the settings.
[[gnu::noinline]] bool study_settings(cmpc::ControllerKind kind, cmpc::fw::LoopSettings& s, std::uint32_t& bitrate) {
  const cmpc::fw::RobotConfig cfg = study_config(plant, kind);
  if (!cmpc::fw::check_robot_config_for(cfg, cfg.horizon.kind, kN, 1).ok()) return false;
  // A float controller decides feasibility at float's tolerance (the configuration's precision
  // default), not at the double one that float cannot resolve.
  s = cmpc::fw::to_loop_settings<Real>(cfg);
  bitrate = cfg.bus.bitrate;
  return true;
}
template <typename Controller>
[[gnu::noinline]] Node<Controller>* start_node(cmpc::ControllerKind kind) {
  cmpc::fw::LoopSettings s;
  std::uint32_t bitrate = 0;
  if (!study_settings(kind, s, bitrate)) return nullptr;
  auto* node = new (node_storage) Node<Controller>();
  if (!node->bus.open(bitrate) || node->loop.configure(s) != cmpc::fw::LoopStatus::Ok) {
    node->~Node<Controller>();
    return nullptr;
  }
  return node;
}

// The loop started at 0, the lock-step ticks 0 .. ticks - 1; 0, or 7 when the plant could not publish.
template <typename Controller>
[[gnu::noinline]] int run_ticks(Node<Controller>& node, cmpc::bm::Scenario scenario, const char* controller,
                                std::int64_t ticks) {
  const std::int64_t period = node.loop.period_ns();
  cmpc::bm::loopback_set_time(0);
  node.loop.start_at(0);
  int status = 0;
  for (std::int64_t k = 0; k < ticks && status == 0; ++k) {
    cmpc::bm::loopback_set_time(k * period);
    if (!plant.publish(k)) status = 7;
    node.loop.wait_release();
    node.loop.run_released();
    const cmpc::fw::TickReport& rep = node.loop.complete();
    plant.consume(k * period);
    put_tick_lines(scenario, static_cast<double>(k) * kDt, controller, rep);
    plant.advance(k);
  }
  return status;
}

template <typename Controller>
int run(cmpc::bm::Scenario scenario, const char* controller) {
  const double run_time = study_run_time();
  const auto ticks = static_cast<std::int64_t>(__builtin_llround(run_time / kDt));
  if (!plant.configure(scenario, run_time + paper::kHorizonTime, cmpc::proto::ProtocolConfig{})) return 5;
  Node<Controller>* node = start_node<Controller>(
      std::is_same<Controller, C1>::value ? cmpc::ControllerKind::Contingency : cmpc::ControllerKind::Regular);
  if (node == nullptr) return 6;
  const int status = run_ticks(*node, scenario, controller, ticks);
  node->~Node<Controller>();
  return status;
}

// Where the image's RAM goes, sizeof on the target: `# sizes,name,bytes,...`, listed by the cross
// check's report (tests/cross/baremetal_check.py). The loop of either controller kind (they share
// node_storage), its parts, the plant node's, and the footstep plan's objects (issue 18).
[[gnu::noinline]] void put_sizes() {  // out of line: its table stays off main()'s frame
  struct Entry {
    const char* name;
    std::uint32_t bytes;
  };
  using Loop1 = cmpc::fw::ControlLoop<C1, cmpc::fw::TargetComputeStats>;
  using Loop2 = cmpc::fw::ControlLoop<C2, cmpc::fw::TargetComputeStats>;
  const Entry sizes[] = {
      {"loop_c1", sizeof(Loop1)},
      {"loop_c2", sizeof(Loop2)},
      {"controller_c1", sizeof(C1)},
      {"controller_c2", sizeof(C2)},
      {"protocol_receiver", sizeof(cmpc::proto::ProtocolReceiver)},
      {"controller_receiver", sizeof(cmpc::proto::ControllerReceiver)},
      {"e2e_monitor", sizeof(cmpc::proto::E2eMonitor)},
      {"compute_stats", sizeof(cmpc::fw::TargetComputeStats)},
      {"loop_settings", sizeof(cmpc::fw::LoopSettings)},
      {"robot_config", sizeof(cmpc::fw::RobotConfig)},
      {"target_plant", sizeof(TargetPlant)},
      {"plant_link", sizeof(cmpc::tools::PlantLink)},
      {"surface_profile", sizeof(cmpc::bm::TargetSurfaceMotion)},
      {"footstep_queue", sizeof(cmpc::FootstepQueue<Real>)},
      {"footstep_plan", sizeof(cmpc::FootstepPlan<Real>)},
      {"plan_assembler", sizeof(cmpc::proto::PlanAssembler)},
      {"assembled_plan", sizeof(cmpc::proto::AssembledPlan)},
  };
  out.put("# sizes");
  for (const Entry& e : sizes) {
    out.put(',');
    out.put(e.name);
    out.put(',');
    out.put_uint(e.bytes);
  }
  out.put('\n');
}

}  // namespace

int main() {
  put_sizes();
  cmpc::bm::run_image(out, sizeof(Real) == 8, "# image,firmware-loop\n", [](cmpc::bm::Scenario s, bool c1) {
    return c1 ? run<C1>(s, "c1") : run<C2>(s, "c2");
  });
}
