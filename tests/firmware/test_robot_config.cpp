// The firmware's own configuration (cmpc_fw/robot_config.hpp and firmware/linux's TOML reader):
// every missing bound and every out-of-range field is refused with its key named, the conversion
// to LoopSettings carries every field, the feasibility tolerance follows the controller's
// precision, a constexpr configuration checks at compile time, and the example robot file
// (config/robot-nao.toml) loads and starts the loop on the in-memory bus with no setpoint before
// a supervisor's Enable.
#include <cmath>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "cmpc_fw/control_loop.hpp"
#include "cmpc_fw/loop_dispatch.hpp"
#include "cmpc_fw/robot_config.hpp"
#include "cmpc_fw_linux/fw_config.hpp"
#include "board_config.hpp"  // firmware/baremetal/boards/mps2: the board's constexpr configuration
#include "cmpc_hal/fake_clock.hpp"
#include "cmpc_hal/memory_bus.hpp"

#include <CppUTest/TestHarness.h>
// After TestHarness.h, which it needs.
#include <CppUTest/MemoryLeakWarningPlugin.h>

namespace fw = cmpc::fw;

namespace {

constexpr fw::RobotConfig with_bounds() {
  fw::RobotConfig c{};
  c.bounds[0] = {-0.1, 0.1, -1.0, 1.0};
  c.bounds[1] = {-0.3, 0.3, -2.0, 2.0};
  return c;
}
constexpr fw::RobotConfig kValid = with_bounds();
// A board's constexpr configuration is checked by the compiler.
static_assert(fw::check_robot_config(kValid).ok(), "the defaults with bounds are valid");
static_assert(fw::check_robot_config_for(kValid, cmpc::ControllerKind::Contingency, 100, 1).ok(), "built for C1, N = 100");
static_assert(!fw::check_robot_config(fw::RobotConfig{}).ok(), "no bounds: refused");
static_assert(fw::period_ns(kValid) == 10000000, "T_c / N = 10 ms");

std::string key_of(const fw::RobotConfig& c) {
  const fw::ConfigCheck r = fw::check_robot_config(c);
  return r.ok() ? std::string("ok") : std::string(r.key);
}

}  // namespace

TEST_GROUP(RobotConfig){
  // Host code (the TOML reader's statics) that CppUTest would report as leaks; LeakSanitizer checks.
  void setup() override { MemoryLeakWarningPlugin::saveAndDisableNewDeleteOverloads(); }
  void teardown() override { MemoryLeakWarningPlugin::restoreNewDeleteOverloads(); }
};

TEST(RobotConfig, EveryMissingBoundIsNamed) {
  const char* keys[2][4] = {{"bounds.x.a_min", "bounds.x.a_max", "bounds.x.j_min", "bounds.x.j_max"},
                            {"bounds.y.a_min", "bounds.y.a_max", "bounds.y.j_min", "bounds.y.j_max"}};
  for (int a = 0; a < 2; ++a)
    for (int f = 0; f < 4; ++f) {
      fw::RobotConfig c = kValid;
      double* field[4] = {&c.bounds[a].a_min, &c.bounds[a].a_max, &c.bounds[a].j_min, &c.bounds[a].j_max};
      *field[f] = fw::kUnset;
      const fw::ConfigCheck r = fw::check_robot_config(c);
      CHECK_FALSE(r.ok());
      STRCMP_EQUAL(keys[a][f], r.key);
      CHECK(std::strstr(r.problem, "missing") != nullptr);
    }
}

TEST(RobotConfig, EveryOutOfRangeFieldIsNamed) {
  struct Case {
    const char* key;
    void (*spoil)(fw::RobotConfig&);
  };
  const Case cases[] = {
      {"robot.g", [](fw::RobotConfig& c) { c.robot.g = 0.0; }},
      {"robot.com_height", [](fw::RobotConfig& c) { c.robot.com_height = -0.26; }},
      {"controller.kind", [](fw::RobotConfig& c) { c.horizon.kind = static_cast<cmpc::ControllerKind>(7); }},
      {"horizon.N", [](fw::RobotConfig& c) { c.horizon.N = 0; }},
      {"horizon.n", [](fw::RobotConfig& c) { c.horizon.n = 4; }},
      {"horizon.T_c", [](fw::RobotConfig& c) { c.horizon.T_c = std::nan(""); }},
      {"horizon.tail", [](fw::RobotConfig& c) { c.horizon.tail = static_cast<cmpc::TailMode>(9); }},
      {"horizon.w_prev", [](fw::RobotConfig& c) { c.horizon.w_prev = -1.0; }},
      {"horizon.fallback_weight", [](fw::RobotConfig& c) { c.horizon.fallback_weight = 0.0; }},
      {"bounds.x.a_min", [](fw::RobotConfig& c) { c.bounds[0].a_min = HUGE_VAL; }},
      {"bounds.x.a_max", [](fw::RobotConfig& c) { c.bounds[0].a_max = -0.2; }},  // below a_min
      {"bounds.y.j_min", [](fw::RobotConfig& c) { c.bounds[1].j_min = 0.0; }},
      {"bounds.y.j_max", [](fw::RobotConfig& c) { c.bounds[1].j_max = -1.0; }},
      {"gait.source", [](fw::RobotConfig& c) { c.gait.source = static_cast<fw::GaitSource>(3); }},
      {"gait.s_y", [](fw::RobotConfig& c) { c.gait.straight_walk.s_y = -0.1; }},
      {"gait.d_x", [](fw::RobotConfig& c) { c.gait.straight_walk.d_x = 0.0; }},
      {"gait.d_y", [](fw::RobotConfig& c) { c.gait.straight_walk.d_y = -0.02; }},
      {"gait.steps", [](fw::RobotConfig& c) { c.gait.straight_walk.steps = 0; }},
      {"gait.T_ss", [](fw::RobotConfig& c) { c.gait.straight_walk.T_ss = 0.0; }},
      {"gait.T_ds", [](fw::RobotConfig& c) { c.gait.straight_walk.T_ds = -0.05; }},
      {"gait.T_init", [](fw::RobotConfig& c) { c.gait.straight_walk.T_init = -1.0; }},
      {"solver.max_iterations", [](fw::RobotConfig& c) { c.solver.max_iterations = -1; }},
      {"solver.feasibility_tol", [](fw::RobotConfig& c) { c.solver.feasibility_tol = -1e-9; }},
      {"bus.base_id", [](fw::RobotConfig& c) { c.bus.base_id = 0x7F0; }},
      {"bus.bitrate", [](fw::RobotConfig& c) { c.bus.bitrate = 2000000; }},
      {"bus.timeout_periods", [](fw::RobotConfig& c) { c.bus.timeout_periods = 1; }},
      {"bus.recovery_every", [](fw::RobotConfig& c) { c.bus.recovery_every = 0; }},
      {"bus.counters_every", [](fw::RobotConfig& c) { c.bus.counters_every = 0; }},
      {"accelerometers.count", [](fw::RobotConfig& c) { c.accelerometers.count = 5; }},
      {"accelerometers.fusion_band", [](fw::RobotConfig& c) { c.accelerometers.fusion_band = -0.05; }},
      {"accelerometers.limit", [](fw::RobotConfig& c) { c.accelerometers.limit = 0.0; }},
      {"accelerometers.max_age_ms", [](fw::RobotConfig& c) { c.accelerometers.max_age_ns = -1; }},
      {"safety.heartbeat_timeout_ms", [](fw::RobotConfig& c) { c.safety.heartbeat_timeout_ns = 0; }},
      {"safety.state_max_age_ms", [](fw::RobotConfig& c) { c.safety.state_max_age_ns = -1; }},
      {"safety.safe_after_stale_ms", [](fw::RobotConfig& c) { c.safety.safe_after_stale_ns = -1; }},
      {"safety.overrun_limit", [](fw::RobotConfig& c) { c.safety.overrun_limit = 2000000; }},
      {"safety.budget_us", [](fw::RobotConfig& c) { c.safety.budget_ns = -1; }},
      {"safety.safe_stop_policy", [](fw::RobotConfig& c) { c.safety.safe_stop_policy = static_cast<fw::SafeStopPolicy>(5); }},
      {"safety.zmp_slew", [](fw::RobotConfig& c) { c.safety.zmp_slew = 0.0; }},
      {"start.policy", [](fw::RobotConfig& c) { c.start.policy = static_cast<fw::StartPolicy>(3); }},
      {"start.max_wait", [](fw::RobotConfig& c) { c.start.max_wait = -0.01; }},
      {"start.max_wait", [](fw::RobotConfig& c) { c.start.max_wait = 1001.0; }},
      {"start.max_wait", [](fw::RobotConfig& c) { c.start.max_wait = fw::kUnset; }},
      {"realtime.priority", [](fw::RobotConfig& c) { c.realtime.priority = 0; }},
      {"realtime.cpu", [](fw::RobotConfig& c) { c.realtime.cpu = -2; }},
  };
  for (const Case& k : cases) {
    fw::RobotConfig c = kValid;
    k.spoil(c);
    STRCMP_EQUAL(k.key, key_of(c).c_str());
  }
}

TEST(RobotConfig, TheBuildsControllerIsChecked) {
  using cmpc::ControllerKind;
  STRCMP_EQUAL("controller.kind", fw::check_robot_config_for(kValid, ControllerKind::Regular, 100, 1).key);
  STRCMP_EQUAL("horizon.N", fw::check_robot_config_for(kValid, ControllerKind::Contingency, 20, 1).key);
  STRCMP_EQUAL("horizon.n", fw::check_robot_config_for(kValid, ControllerKind::Contingency, 100, 2).key);
  fw::RobotConfig c = kValid;
  c.horizon.T_c = 1.0 + 1e-9;  // 10.00000001 ms: not a whole number of ns
  STRCMP_EQUAL("horizon.T_c", fw::check_robot_config_for(c, ControllerKind::Contingency, 100, 1).key);
  // The firmware executables' dispatch knows the same horizons.
  CHECK(fw::firmware_horizon(100));
  CHECK(fw::firmware_horizon(20));
  CHECK_FALSE(fw::firmware_horizon(50));
}

TEST(RobotConfig, LoopSettingsCarryEveryField) {
  fw::RobotConfig c = kValid;
  c.robot = {9.8, 0.5};
  c.horizon.T_c = 0.8;
  c.horizon.tail = cmpc::TailMode::Truncated;
  c.horizon.w_prev = 2.0;
  c.horizon.fallback_weight = 1e4;
  c.gait.straight_walk.s_x = 0.07;
  c.solver = {40, 1e-9};
  c.bus = {0x200, 500000, 4, 7, 5};
  c.accelerometers = {3, 0.1, 20.0, 12000000};
  c.safety = {true, 200000000, 20000000, 60000000, 4, 9000000, fw::SafeStopPolicy::FollowPlan, 0.25};
  c.start = {fw::StartPolicy::Refuse, 0.37};
  const fw::LoopSettings s = fw::to_loop_settings<double>(c);
  for (int a = 0; a < 2; ++a) {
    DOUBLES_EQUAL(9.8, s.axis[a].model.g, 0.0);
    DOUBLES_EQUAL(0.5, s.axis[a].model.l, 0.0);
    DOUBLES_EQUAL(0.8, s.axis[a].horizon_time, 0.0);
    CHECK(s.axis[a].tail == cmpc::TailMode::Truncated);
    DOUBLES_EQUAL(2.0, s.axis[a].w_prev, 0.0);
    DOUBLES_EQUAL(1e4, s.axis[a].rho_scale, 0.0);
    DOUBLES_EQUAL(c.bounds[a].a_min, s.axis[a].bounds.a_min, 0.0);
    DOUBLES_EQUAL(c.bounds[a].a_max, s.axis[a].bounds.a_max, 0.0);
    DOUBLES_EQUAL(c.bounds[a].j_min, s.axis[a].bounds.j_min, 0.0);
    DOUBLES_EQUAL(c.bounds[a].j_max, s.axis[a].bounds.j_max, 0.0);
  }
  DOUBLES_EQUAL(0.07, s.gait.s_x, 0.0);
  LONGS_EQUAL(40, s.solver.max_iterations);
  DOUBLES_EQUAL(1e-9, s.solver.feasibility_tol, 0.0);
  LONGS_EQUAL(0x200, s.protocol.base_id);
  LONGS_EQUAL(4, s.timeout_periods);
  LONGS_EQUAL(7, s.bus_recovery_every);
  LONGS_EQUAL(5, s.counters_every);
  LONGS_EQUAL(3, s.accel_sources);
  DOUBLES_EQUAL(0.1, s.fusion.band, 0.0);
  DOUBLES_EQUAL(20.0, s.fusion.limit, 0.0);
  CHECK_EQUAL(12000000, s.accel_max_age_ns);
  CHECK(s.start_enabled);
  CHECK_EQUAL(200000000, s.heartbeat_timeout_ns);
  CHECK_EQUAL(20000000, s.state_max_age_ns);
  CHECK_EQUAL(60000000, s.safe_after_stale_ns);
  LONGS_EQUAL(4, s.overrun_limit);
  CHECK_EQUAL(9000000, s.budget_ns);
  CHECK(s.safe_stop_policy == fw::SafeStopPolicy::FollowPlan);
  DOUBLES_EQUAL(0.25, s.zmp_slew_m_per_s, 0.0);
  CHECK(s.start_policy == fw::StartPolicy::Refuse);
  DOUBLES_EQUAL(0.37, s.start_max_wait_s, 0.0);
}

// The start policy's default is today's behaviour: a configuration without [start] starts on the
// enable, and the loop computes no certificate.
TEST(RobotConfig, TheStartPolicyDefaultsToNone) {
  const fw::RobotConfig c = kValid;
  CHECK(c.start.policy == fw::StartPolicy::None);
  CHECK(fw::to_loop_settings<double>(c).start_policy == fw::StartPolicy::None);
  fw::RobotConfig d;
  const fw::host::ConfigLoad r = fw::host::load_robot_config(CMPC_ROBOT_NAO_CONFIG, {}, d);
  CHECK_TEXT(r.ok, r.error.c_str());
  CHECK(d.start.policy == fw::StartPolicy::None);
  DOUBLES_EQUAL(1.0, d.start.max_wait, 0.0);
  const fw::host::ConfigLoad w = fw::host::load_robot_config(CMPC_ROBOT_NAO_CONFIG, {"start.policy=\"wait\"", "start.max_wait=0.5"}, d);
  CHECK_TEXT(w.ok, w.error.c_str());
  CHECK(d.start.policy == fw::StartPolicy::Wait);
  DOUBLES_EQUAL(0.5, d.start.max_wait, 0.0);
}

TEST(RobotConfig, FeasibilityToleranceFollowsThePrecision) {
  fw::RobotConfig c = kValid;  // feasibility_tol 0: by precision, from core's one definition
  DOUBLES_EQUAL(static_cast<double>(cmpc::default_feasibility_tol<double>()), fw::to_loop_settings<double>(c).solver.feasibility_tol, 0.0);
  DOUBLES_EQUAL(static_cast<double>(cmpc::default_feasibility_tol<float>()), fw::to_loop_settings<float>(c).solver.feasibility_tol, 0.0);
  CHECK(fw::to_loop_settings<float>(c).solver.feasibility_tol > 1e-7);
  c.solver.feasibility_tol = 3e-8;  // given: used as given
  DOUBLES_EQUAL(3e-8, fw::to_loop_settings<float>(c).solver.feasibility_tol, 0.0);
}

TEST(RobotConfig, FileKeysAreCheckedAndNamed) {
  fw::RobotConfig c;
  const fw::host::ConfigLoad ok = fw::host::load_robot_config(CMPC_ROBOT_NAO_CONFIG, {}, c);
  CHECK_TEXT(ok.ok, ok.error.c_str());
  struct Case {
    const char* set;
    const char* key;
  };
  const Case cases[] = {{"bounds.x.a_min=nan", "bounds.x.a_min"},  {"bounds.y.j_max=\"fast\"", "bounds.y.j_max"},
                        {"horizon.N=100.5", "horizon.N"},          {"bus.base_id=4096", "bus.base_id"},
                        {"bus.timeout_periods=300", "bus.timeout_periods"},
                        {"safety.heartbeat_timeout_ms=1e300", "safety.heartbeat_timeout_ms"},
                        {"safety.heartbeat_timeout_ms=0", "safety.heartbeat_timeout_ms"},
                        {"safety.safe_stop_policy=walk_on", "safety.safe_stop_policy"},
                        {"safety.start_enabled=1", "safety.start_enabled"},
                        {"start.policy=\"later\"", "start.policy"}, {"start.max_wait=-1", "start.max_wait"},
                        {"start.max_wait=\"long\"", "start.max_wait"}, {"start.wait=1", "start.wait"},
                        {"realtime.priority=100", "realtime.priority"},  {"gait.frobnicate=1", "gait.frobnicate"},
                        {"nokey", "nokey"}};
  for (const Case& k : cases) {
    fw::RobotConfig d;
    const fw::host::ConfigLoad r = fw::host::load_robot_config(CMPC_ROBOT_NAO_CONFIG, {k.set}, d);
    CHECK_FALSE_TEXT(r.ok, k.set);
    CHECK_TEXT(r.error.find(k.key) != std::string::npos, (std::string(k.set) + " -> " + r.error).c_str());
    CHECK_TEXT(r.error.find('\n') == std::string::npos, r.error.c_str());
  }
  // A file that does not exist, by name.
  fw::RobotConfig d;
  const fw::host::ConfigLoad missing = fw::host::load_robot_config("/nonexistent/robot.toml", {}, d);
  CHECK_FALSE(missing.ok);
  CHECK(missing.error.find("/nonexistent/robot.toml") != std::string::npos);
  // With no file every bound is missing; the first is named.
  const fw::host::ConfigLoad none = fw::host::load_robot_config("", {}, d);
  CHECK_FALSE(none.ok);
  CHECK_TEXT(none.error.find("bounds.x.a_min: missing") != std::string::npos, none.error.c_str());
}

TEST(RobotConfig, PrintedConfigurationReadsBackTheSame) {
  // Every key away from its default, so that a writer or reader that drops one shows.
  const std::vector<std::string> sets = {
      "controller.kind=\"c2\"", "horizon.N=20", "horizon.tail=\"truncated\"", "horizon.w_prev=0.5",
      "horizon.fallback_weight=12345.678", "gait.init_region=\"moving\"", "gait.plan_end=\"stop\"",
      "gait.first=\"left\"", "gait.steps=9", "solver.max_iterations=77", "solver.feasibility_tol=3.3e-9",
      "bus.base_id=0x200", "bus.bitrate=500000", "bus.timeout_periods=4", "bus.recovery_every=3",
      "bus.counters_every=7", "accelerometers.count=3", "accelerometers.fusion_band=0.07",
      "accelerometers.limit=12.5", "accelerometers.max_age_ms=12.345678", "safety.start_enabled=true",
      "safety.heartbeat_timeout_ms=250", "safety.state_max_age_ms=17.5", "safety.safe_after_stale_ms=75",
      "safety.overrun_limit=0", "safety.budget_us=8000.5", "safety.safe_stop_policy=\"follow_plan\"",
      "safety.zmp_slew=0.123456789", "start.policy=\"refuse\"", "start.max_wait=0.75", "realtime.priority=70", "realtime.cpu=1", "realtime.lock_memory=false"};
  fw::RobotConfig a;
  const fw::host::ConfigLoad la = fw::host::load_robot_config(CMPC_ROBOT_NAO_CONFIG, sets, a);
  CHECK_TEXT(la.ok, la.error.c_str());
  const std::string text = fw::host::to_toml(a);
  const std::string path = std::string(CMPC_TEST_TMP_DIR) + "/printed_robot.toml";
  std::FILE* f = std::fopen(path.c_str(), "w");
  CHECK(f != nullptr);
  std::fputs(text.c_str(), f);
  std::fclose(f);
  fw::RobotConfig b;
  const fw::host::ConfigLoad lb = fw::host::load_robot_config(path, {}, b);
  CHECK_TEXT(lb.ok, lb.error.c_str());
  STRCMP_EQUAL(text.c_str(), fw::host::to_toml(b).c_str());
  // The printed values are the loaded ones (the conversion in between loses nothing).
  CHECK(b.horizon.kind == cmpc::ControllerKind::Regular);
  LONGS_EQUAL(0x200, b.bus.base_id);
  CHECK_EQUAL(12345678, b.accelerometers.max_age_ns);
  CHECK_EQUAL(8000500, b.safety.budget_ns);
  DOUBLES_EQUAL(0.123456789, b.safety.zmp_slew, 0.0);
  CHECK(b.start.policy == fw::StartPolicy::Refuse);
  DOUBLES_EQUAL(0.75, b.start.max_wait, 0.0);
  CHECK_FALSE(b.realtime.lock_memory);
  CHECK(std::memcmp(&a.bounds, &b.bounds, sizeof a.bounds) == 0);
}

TEST(RobotConfig, TheExampleRobotStartsWithoutSetpointsBeforeEnable) {
  fw::RobotConfig c;
  const fw::host::ConfigLoad load = fw::host::load_robot_config(CMPC_ROBOT_NAO_CONFIG, {}, c);
  CHECK_TEXT(load.ok, load.error.c_str());
  CHECK_FALSE(c.safety.start_enabled);
  CHECK(fw::check_robot_config_for(c, c.horizon.kind, c.horizon.N, c.horizon.n).ok());
  cmpc::hal::FakeClock clock(0);
  auto bus = std::make_unique<cmpc::hal::MemoryBus>(clock, 2);
  cmpc::hal::MemoryBusNode& loop_node = bus->node(0);
  cmpc::hal::MemoryBusNode& listener = bus->node(1);
  bool ran = false;
  CHECK(fw::dispatch_controller<double>(c.horizon.kind, c.horizon.N, c.horizon.n, [&](auto tag) {
    using Controller = typename decltype(tag)::type;
    auto loop = std::make_unique<fw::ControlLoop<Controller>>(loop_node, clock, clock);
    LONGS_EQUAL(static_cast<int>(fw::LoopStatus::Ok), static_cast<int>(loop->configure(fw::to_loop_settings<double>(c))));
    CHECK_EQUAL(10000000, loop->period_ns());
    loop->start_at(0);
    for (int k = 0; k < 20; ++k) {
      (void)clock.set(static_cast<std::int64_t>(k) * loop->period_ns());
      loop->step();
      CHECK_FALSE(loop->report().setpoint_sent);
    }
    LONGS_EQUAL(20, static_cast<long>(loop->counters().ticks));
    CHECK(loop->counters().status_sent > 0);
    LONGS_EQUAL(0, static_cast<long>(loop->counters().setpoints_sent));
    ran = true;
  }));
  CHECK(ran);
  // The bus carried the status frames and no ZmpSetpoint.
  cmpc::hal::TimestampedFrame f;
  const std::uint32_t zmp_id = cmpc::proto::can_id(cmpc::proto::ProtocolConfig{c.bus.base_id}, cmpc::proto::Message::ZmpSetpoint);
  int frames = 0;
  while (listener.receive(f) == cmpc::hal::ReceiveResult::Frame) {
    ++frames;
    CHECK(f.frame.id != zmp_id);
  }
  CHECK(frames >= 20);
}

TEST(RobotConfig, TheBoardsConfigurationIsTheExampleRobot) {
  // firmware/baremetal/boards/mps2/board_config.hpp compiles in what config/robot-nao.toml says.
  fw::RobotConfig file;
  const fw::host::ConfigLoad load = fw::host::load_robot_config(CMPC_ROBOT_NAO_CONFIG, {}, file);
  CHECK_TEXT(load.ok, load.error.c_str());
  STRCMP_EQUAL(fw::host::to_toml(file).c_str(), fw::host::to_toml(cmpc::board::kBoardConfig).c_str());
}
