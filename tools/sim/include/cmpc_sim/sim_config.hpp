// The simulator's configuration: one TOML file (keys follow the contract's symbols), overridden by
// `--set section.key=value`, validated as a whole. Every error is a ConfigError naming its key.
//
// Disturbance bounds: [x]/[y] a_min and a_max are optional. When absent, the scenario supplies them
// (contract section 9: sine +-amplitude, random +-its generator bound, margin +-A (2 pi f)^2 on the
// moving axis, 0 elsewhere). When given, explicitly in the file or with --set, the given value is
// used as it is for every run of that config, including every grid point of a sweep: that is how a
// mis-specified bound is studied.
#pragma once
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "cmpc/condensed_qp.hpp"
#include "cmpc/disturbance_envelope.hpp"
#include "cmpc/zmp_region_plan.hpp"
#include "cmpc_tools/horizons.hpp"
#include "cmpc_tools/paper_setup.hpp"
#include "cmpc_tools/planner_config.hpp"
#include "cmpc_sim/surface_motion.hpp"

namespace cmpc::sim {

// Horizons compiled into the simulator (template instantiations) and n: the tools' one list.
using cmpc::tools::kMaxCoupled;
using cmpc::tools::kSupportedHorizons;
using cmpc::tools::supported_horizons_text;

// Hard limits of what a configuration may ask for, whatever --allow-large says: beyond them a count
// would not fit the types that hold it. The softer cost limits are in run_cost.hpp.
inline constexpr std::int64_t kMaxSteps = 1000000;          // gait.steps, margins.*_steps, map.steps
inline constexpr std::int64_t kMaxMapCount = 10000;         // map.f_count, map.acc_count
inline constexpr double kMaxTicksPerRun = 1e9;              // ticks of one axis run
inline constexpr double kMaxGridCount = 1e6;                // values of one margin search grid
inline constexpr double kMaxKnots = 1e9;                    // knots of the random scenario, per axis
inline constexpr std::uintmax_t kMaxConfigFileBytes = 1u << 20;  // a TOML file larger is refused

// Number of values start, start + step, ... <= max (to 1e-9 step), computed in double and
// bounded: throws ConfigError(step_key) when it is 0 or above kMaxGridCount.
int checked_grid_count(double start, double step, double max, const std::string& step_key);
// Ticks of one axis run of `c` (llround(duration / dt)), computed in double.
double run_ticks(double duration, double dt);

class ConfigError : public std::runtime_error {
 public:
  ConfigError(std::string key, const std::string& message)
      : std::runtime_error(key + ": " + message), key_(std::move(key)) {}
  const std::string& key() const { return key_; }

 private:
  std::string key_;
};

// The controller one axis run drives is core's ControllerKind (C1 = Contingency, C2 = Regular;
// named "c1"/"c2" by core's to_string); the choice of a run (controller.kind) is one of them or both.
using cmpc::ControllerKind;  // so that cmpc::sim::ControllerKind names it for the tools
using cmpc::to_string;       // and cmpc::sim::to_string names core's too
enum class ControllerChoice : unsigned char { C1, C2, Both };
constexpr const char* controller_label(ControllerKind c) { return c == ControllerKind::Contingency ? "C1" : "C2"; }  // as in the paper
constexpr const char* to_string(ControllerChoice c) {
  return c == ControllerChoice::Both ? "both" : to_string(c == ControllerChoice::C1 ? ControllerKind::Contingency : ControllerKind::Regular);
}
// "c1" or "c2" (not "both"); false for anything else.
inline bool parse_controller_id(const std::string& s, ControllerKind& out) {
  for (ControllerKind c : {ControllerKind::Contingency, ControllerKind::Regular})
    if (s == to_string(c)) {
      out = c;
      return true;
    }
  return false;
}

struct AxisBoundsConfig {
  std::optional<double> a_min;  // m/s^2; absent: the scenario's bound
  std::optional<double> a_max;
  double j_min = -1.0;  // m/s^3
  double j_max = 1.0;
};

struct MarginsConfig {
  double amplitude_f = 1.25;       // Hz, frequency of the amplitude search
  double amplitude_start = 0.01;   // m/s^2, acceleration amplitude A (2 pi f)^2
  double amplitude_step = 0.01;
  double amplitude_max = 3.0;      // grid upper limit
  double frequency_A = 0.005;      // m, position amplitude of the frequency search
  double frequency_start = 0.05;   // Hz
  double frequency_step = 0.01;
  double frequency_max = 8.0;      // grid upper limit
  int paper_steps = 7;             // protocol "paper"
  int sustained_steps = 20;        // protocol "sustained"
  int workers = 2;                 // threads
};

struct MapConfig {
  double f_min = 0.1;  // Hz
  double f_max = 3.0;
  int f_count = 30;
  double acc_min = 0.02;  // m/s^2, acceleration amplitude
  double acc_max = 1.5;
  int acc_count = 75;
  int steps = 7;  // gait steps of each cell's run
};

// The start policy (contract section 11.4): what a run does when core's start certificate says
// tick 0 cannot carry the configured bounds with the configured initial double stance.
enum class StartPolicy : unsigned char {
  None,    // default: start at once whatever the certificate says (every output as before)
  Wait,    // extend the initial double stance by the certificate's wait, at most max_wait
  Refuse,  // do not start unless tick 0 is certified with the configured stance
};
constexpr const char* to_string(StartPolicy p) {
  return p == StartPolicy::None ? "none" : (p == StartPolicy::Wait ? "wait" : "refuse");
}
struct StartConfig {
  StartPolicy policy = StartPolicy::None;
  double max_wait = 1.0;  // s, longest extra double stance `wait` accepts; one value for every run
};

struct ReportConfig {
  double plan_at_sine = 1.02;   // s, C1's predicted plans of Fig. 5
  double plan_at_random = 0.8;  // s
};

struct SimConfig {
  // [model]
  double g = 9.81;
  double l = 0.26;
  // [horizon]
  int N = tools::paper::kN;
  double T_c = tools::paper::kHorizonTime;
  int n = 1;
  TailMode tail = TailMode::Hold;
  double w_prev = 0.0;
  // [gait]
  GaitParams<double> gait{};
  // [x], [y]
  AxisBoundsConfig x{std::nullopt, std::nullopt, -tools::paper::kJerkBound[0], tools::paper::kJerkBound[0]};
  AxisBoundsConfig y{std::nullopt, std::nullopt, -tools::paper::kJerkBound[1], tools::paper::kJerkBound[1]};
  // [scenario]
  ScenarioConfig scenario{};
  // [controller], [solver]
  ControllerChoice controller = ControllerChoice::Both;
  double rho_scale = tools::paper::kRhoScale;
  int max_iterations = 0;  // 0: the solver's default cap (4 x its variable capacity)
  double feasibility_tol = tools::paper::kFeasibilityTol;
  // [run]
  double duration = 0.0;  // s; 0: T_init + steps (T_ss + T_ds)
  int substeps = tools::paper::kSubsteps;  // RK4 sub-steps per tick (contract: 10)
  // [margins], [map], [report]
  MarginsConfig margins{};
  MapConfig map{};
  ReportConfig report{};
  // [start]
  StartConfig start{};
  // [planner]: the planner node's scenario (tools/common planner_config.hpp). Run by cmpc-sil and
  // cmpc-plant (the firmware's gait then comes from the planner); cmpc-sim refuses one.
  tools::PlannerConfig planner{};

  double dt() const { return T_c / N; }
  double run_duration() const;  // duration, or the gait's walk duration
  const AxisBoundsConfig& bounds(Axis a) const { return a == Axis::X ? x : y; }
};

// Loads `file` (empty: the built-in defaults, which are the paper's) and applies `sets`
// ("section.key=value"). The file must be a readable regular file of at most kMaxConfigFileBytes;
// otherwise the ConfigError names the file.
// ("section.key=value"; the value is read as a TOML value, or as a string when it does not parse
// as one). Throws ConfigError.
SimConfig load_config(const std::string& file, const std::vector<std::string>& sets);

// The effective configuration as TOML text, every key, so that a run can be reproduced from it.
// a_min/a_max appear only when they were given.
std::string to_toml(const SimConfig& c);

// The list of accepted keys with their types, for --help-config.
std::string describe_keys();

}  // namespace cmpc::sim
