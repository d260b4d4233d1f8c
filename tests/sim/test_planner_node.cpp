// The planner node (tools/common planner_node.hpp) against a stand-in controller on the in-memory
// bus: the controller's side of the footstep-plan messages -- proto::ProtocolReceiver, then
// proto::PlanAssembler, then core's FootstepQueue<double, 16>::replan and advance -- answering in
// PlanStatus every period with the plan clock, ActiveStep and StepsLeft as the contract says.
// Checked: every plan the node sends assembles into exactly the plan it meant (the wire's 0.1 mm,
// 1 ms and 1 mrad quanta), the first walk is sent before tick 0, appends join the last queued step
// (FirstIndex = last + 1, StartTime = its double stance's end) and never queue more than 16 steps,
// the heartbeat goes every 100 ms, a walk after standing starts at ActiveStep, and the refusal
// scenarios' plans get the queue's refusals (late, in_single_stance, and inconsistent for the
// partial plan dropped by the next id). The closed form's infeasible answer needs the firmware:
// tests/firmware's planner scenarios run it end to end.
#include <cmath>
#include <cstdint>
#include <vector>

#include "cmpc/footstep_queue.hpp"
#include "cmpc_hal/can_protocol.hpp"
#include "cmpc_hal/fake_clock.hpp"
#include "cmpc_hal/memory_bus.hpp"
#include "cmpc_hal/plan_assembler.hpp"
#include "cmpc_tools/planner_node.hpp"
#include "cmpc_tools/planner_script.hpp"
#include "cmpc_sim/sim_config.hpp"

#include "sim_test_support.hpp"  // last: CppUTest redefines new

using namespace cmpc;
using tools::PlanKind;
using tools::PlannerConfig;
using tools::PlannerNode;
using tools::PlannerScenario;
using tools::PlannerScript;

namespace {

constexpr std::int64_t kPeriodNs = 10000000;  // 10 ms, the paper's dt
constexpr double kHalf = 0.01;                // the paper's feet: d_x = d_y = 0.02 m

// What the stand-in controller saw and answered.
struct Received {
  proto::AssembledPlan plan{};
  std::int64_t tick = 0;
  std::uint8_t answer = 0;
  int queued_before = 0;
};

class FakeController {
 public:
  explicit FakeController(hal::CanBus& bus) : bus_(bus) {
    CHECK(queue_.place_feet(FootBox<double>{0.0, 0.05, kHalf, kHalf}, FootBox<double>{0.0, -0.05, kHalf, kHalf}) ==
          Status::Ok);
    queue_.set_next_index(1);
  }

  // Tick k: takes the frames the planner sent before it, answers, walks the queue, sends PlanStatus.
  void tick(std::int64_t k, std::int64_t now_ns) {
    const double t = static_cast<double>(k) * 0.01;
    hal::TimestampedFrame f;
    while (bus_.receive(f) == hal::ReceiveResult::Frame) {
      proto::DecodedFrame d;
      if (!rx_.receive(f, d).usable()) {
        ++rejected;
        continue;
      }
      proto::PlannerHeartbeatMsg hb;
      if (proto::unpack(d, hb)) {
        heartbeat_ns.push_back(f.rx_time_ns);
        heartbeat_ids.push_back(hb.plan_id);
      }
      const std::uint8_t dropping = assembler_.active() ? pending_id_ : 0;
      proto::AssembledPlan out;
      const proto::AssemblyStatus s = assembler_.add(d, out);
      if (s == proto::AssemblyStatus::Restarted) answer(dropping, 3);
      if (s == proto::AssemblyStatus::Pending || s == proto::AssemblyStatus::Restarted) pending_id_ = plan_id_of(d);
      if (s == proto::AssemblyStatus::Complete) take(out, k, t);
    }
    queue_.advance(t);
    max_queued = queue_.count() > max_queued ? queue_.count() : max_queued;
    proto::PlanStatusMsg st;
    st.plan_id = last_id_;
    st.answer = last_answer_;
    const int slot = queue_.active_slot(t);
    st.active_step = static_cast<std::uint16_t>(queue_.head_index() + (slot > 0 ? slot : 0));
    st.steps_left = static_cast<std::uint8_t>(queue_.count());
    st.walking = slot >= 0;
    st.plan_clock_s = t;
    hal::CanFrame out;
    CHECK(proto::encode(kConfig, st, tx_.take(proto::Message::PlanStatus), out) == proto::EncodeStatus::Ok);
    CHECK(bus_.send(out) == hal::SendResult::Sent);
    (void)now_ns;
  }

  const FootstepQueue<double, 16>& queue() const { return queue_; }
  std::vector<Received> plans;
  std::vector<std::int64_t> heartbeat_ns;
  std::vector<std::uint8_t> heartbeat_ids;
  int max_queued = 0;
  int rejected = 0;

 private:
  static std::uint8_t plan_id_of(const proto::DecodedFrame& d) {
    proto::FootstepPlanHeaderMsg h;
    proto::FootstepPlacementMsg p;
    proto::FootstepTimingMsg t;
    if (proto::unpack(d, h)) return h.plan_id;
    if (proto::unpack(d, p)) return p.plan_id;
    if (proto::unpack(d, t)) return t.plan_id;
    return 0;
  }
  void answer(std::uint8_t id, std::uint8_t a) {
    last_id_ = id;
    last_answer_ = a;
  }
  void take(const proto::AssembledPlan& a, std::int64_t k, double t) {
    FootstepPlan<double, 16> p;
    p.plan_id = a.plan_id;
    p.first_index = a.first_index;
    p.start_time = a.start_time_s;
    p.count = a.count;
    p.complete = true;
    for (int i = 0; i < a.count; ++i) {
      const proto::AssembledStep& s = a.steps[i];
      Footstep<double>& q = p.steps[i];
      q.index = a.first_index + i;
      q.foot = s.left ? Foot::Left : Foot::Right;
      q.box = turned_foot_box<double>(s.x_m, s.y_m, kHalf, kHalf, s.yaw_rad);
      q.t_ss = s.single_stance_s;
      q.t_ds = s.double_stance_s;
    }
    Received r;
    r.plan = a;
    r.tick = k;
    r.queued_before = queue_.count();
    r.answer = static_cast<std::uint8_t>(queue_.replan(p, t));
    plans.push_back(r);
    answer(a.plan_id, r.answer);
  }

  hal::CanBus& bus_;
  const proto::ProtocolConfig kConfig{};
  proto::ProtocolReceiver rx_{proto::ProtocolConfig{}};
  proto::SenderCounters tx_{};
  proto::PlanAssembler assembler_;
  FootstepQueue<double, 16> queue_;
  std::uint8_t last_id_ = 0, last_answer_ = proto::kPlanAnswerNone, pending_id_ = 0;
};

struct Rig {
  hal::FakeClock clock{0};
  hal::MemoryBus bus{clock, 2};
  FakeController controller{bus.node(0)};
  PlannerScript script;
  PlannerNode node;
  Rig(const PlannerConfig& p, const GaitParams<double>& g, double seconds)
      : script(tools::build_script(p, g, seconds + 1.0)), node(proto::ProtocolConfig{}, bus.node(1), script) {}
  // The lock-step order of cmpc-sil: the planner before the burst, then the controller's tick.
  void run(double seconds) {
    const auto ticks = static_cast<std::int64_t>(std::llround(seconds / 0.01));
    for (std::int64_t k = 0; k < ticks; ++k) {
      clock.set(k * kPeriodNs);
      node.poll(k, clock.now_ns());
      controller.tick(k, clock.now_ns());
    }
  }
};

PlannerConfig scenario(PlannerScenario s) {
  PlannerConfig p;
  p.scenario = s;
  return p;
}

// The assembled plan equals the plan the node meant, at the wire's quanta.
void check_same(const tools::SentPlan& sent, const proto::AssembledPlan& got) {
  CHECK_EQUAL(sent.plan_id, got.plan_id);
  CHECK_EQUAL(sent.first_index & 0xFFFF, got.first_index);
  DOUBLES_EQUAL(static_cast<double>(sent.start_ms) * 1e-3, got.start_time_s, 1e-12);
  CHECK_EQUAL(sent.steps.size(), static_cast<std::size_t>(got.count));
  for (std::size_t i = 0; i < sent.steps.size(); ++i) {
    const tools::ScriptStep& s = sent.steps[i];
    const proto::AssembledStep& g = got.steps[i];
    CHECK_EQUAL(s.foot == Foot::Left, g.left);
    DOUBLES_EQUAL(s.x, g.x_m, 0.5e-4 + 1e-12);  // 0.1 mm quanta
    DOUBLES_EQUAL(s.y, g.y_m, 0.5e-4 + 1e-12);
    DOUBLES_EQUAL(s.yaw, g.yaw_rad, 0.5e-3 + 1e-12);  // 1 mrad
    DOUBLES_EQUAL(static_cast<double>(s.t_ss_ms) * 1e-3, g.single_stance_s, 1e-12);
    DOUBLES_EQUAL(static_cast<double>(s.t_ds_ms) * 1e-3, g.double_stance_s, 1e-12);
  }
}

// Every plan the controller assembled is one the node sent, the same, in order; returns how many.
std::size_t check_all_assembled(const Rig& r) {
  std::size_t j = 0;
  for (const Received& got : r.controller.plans) {
    while (j < r.node.plans().size() && r.node.plans()[j].plan_id != got.plan.plan_id) ++j;
    CHECK(j < r.node.plans().size());
    check_same(r.node.plans()[j], got.plan);
    CHECK_EQUAL(static_cast<int>(got.answer), static_cast<int>(r.node.plans()[j].answer));
    ++j;
  }
  return r.controller.plans.size();
}

}  // namespace

TEST_GROUP(PlannerNode){};

TEST(PlannerNode, StraightWalkIsTheConfiguredWalkAndAppendsJoinTheQueue) {
  GaitParams<double> g;  // the paper's, plan_end continue
  Rig r(scenario(PlannerScenario::Straight), g, 4.0);
  r.run(4.0);
  const auto& plans = r.node.plans();
  CHECK(plans.size() >= 10);
  // The first walk before tick 0: steps 1..16 from T_init, the straight walk's landings.
  CHECK(plans[0].kind == PlanKind::Walk);
  CHECK_EQUAL(0, plans[0].tick_sent);
  CHECK_EQUAL(1, plans[0].first_index);
  CHECK_EQUAL(250, plans[0].start_ms);
  CHECK_EQUAL(16u, plans[0].steps.size());
  ZmpRegionPlan<double> zp;
  CHECK(zp.configure(g) == Status::Ok);
  for (const tools::ScriptStep& s : plans[0].steps) {
    DOUBLES_EQUAL(zp.landing(s.index, Axis::X), s.x, 0.0);
    DOUBLES_EQUAL(zp.landing(s.index, Axis::Y), s.y, 0.0);
    CHECK(zp.swing_foot(s.index) == s.foot);
    CHECK_EQUAL(250 + 150 * (s.index - 1), s.start_ms);
  }
  // Appends: FirstIndex = last queued + 1, StartTime = its end; every one accepted; never > 16.
  std::int32_t last = plans[0].first_index + static_cast<std::int32_t>(plans[0].steps.size()) - 1;
  std::int64_t end = plans[0].steps.back().end_ms();
  for (std::size_t i = 1; i < plans.size(); ++i) {
    CHECK(plans[i].kind == PlanKind::Append);
    CHECK_EQUAL(last + 1, plans[i].first_index);
    CHECK_EQUAL(end, plans[i].start_ms);
    last = plans[i].first_index + static_cast<std::int32_t>(plans[i].steps.size()) - 1;
    end = plans[i].steps.back().end_ms();
  }
  CHECK_EQUAL(plans.size(), check_all_assembled(r));
  for (const tools::SentPlan& p : plans) CHECK_EQUAL(0, p.answer);
  CHECK_EQUAL(16, r.controller.max_queued);
  // The script (made to 5 s) is all queued by 4 s: steps 25 (under way at 3.99 s) to 32.
  CHECK_EQUAL(32, r.node.queued_last());
  CHECK_EQUAL(32, r.node.script().last_index());
  CHECK_EQUAL(8, r.controller.queue().count());
  CHECK_EQUAL(0, r.controller.rejected);
}

TEST(PlannerNode, HeartbeatEveryHundredMillisecondsWithTheLastPlanId) {
  Rig r(scenario(PlannerScenario::Straight), GaitParams<double>{}, 3.0);
  r.run(3.0);
  const std::vector<std::int64_t>& hb = r.controller.heartbeat_ns;
  CHECK_EQUAL(30u, hb.size());  // 0, 100, ..., 2900 ms
  for (std::size_t i = 0; i < hb.size(); ++i) CHECK_EQUAL(static_cast<std::int64_t>(i) * 100000000, hb[i]);
  CHECK_EQUAL(30u, r.node.counters().heartbeats);
  // Each names the plan sent last before it (a poll sends its heartbeat before its plan).
  for (std::size_t i = 0; i < hb.size(); ++i) {
    std::uint8_t id = 0;
    for (const tools::SentPlan& p : r.node.plans())
      if (p.tick_sent < static_cast<std::int64_t>(i) * 10) id = p.plan_id;
    CHECK_EQUAL(id, r.controller.heartbeat_ids[i]);
  }
  CHECK(r.controller.heartbeat_ids.back() != 0);
}

TEST(PlannerNode, TurnFeetFollowTheArcAndCloseSideBySide) {
  PlannerConfig p = scenario(PlannerScenario::Turn);
  p.turn_radius = 0.5;
  p.turn_angle = 1.5707963;
  const GaitParams<double> g;
  const PlannerScript s = tools::build_script(p, g, 0.0);
  // 0.785 m of arc in strides of about 0.05 m, the last three shrinking (3/4, 1/2, 1/4): 18 steps
  // and the closing one.
  CHECK_EQUAL(19u, s.steps.size());
  for (const tools::ScriptStep& st : s.steps) {
    // Each foot half the step width off the centre line, on its own side, yaw the tangent.
    const double cx = 0.5 * std::sin(st.yaw), cy = 0.5 * (1.0 - std::cos(st.yaw));
    DOUBLES_EQUAL(0.05, std::hypot(st.x - cx, st.y - cy), 1e-12);
    const double side = -(st.x - cx) * std::sin(st.yaw) + (st.y - cy) * std::cos(st.yaw);
    DOUBLES_EQUAL(st.foot == Foot::Left ? 0.05 : -0.05, side, 1e-12);
  }
  const tools::ScriptStep& a = s.steps[17];
  const tools::ScriptStep& b = s.steps[18];
  DOUBLES_EQUAL(1.5707963, a.yaw, 1e-12);
  DOUBLES_EQUAL(a.yaw, b.yaw, 0.0);
  DOUBLES_EQUAL(0.1, std::hypot(a.x - b.x, a.y - b.y), 1e-12);
  CHECK(a.foot != b.foot);
  // Sent and walked: a walk plan of 16 (the queue's size), then appends as steps end, 19 in all.
  Rig r(p, g, s.end_s() + 0.5);
  r.run(s.end_s() + 0.5);
  CHECK_EQUAL(16u, r.node.plans()[0].steps.size());
  std::size_t sent = 0;
  for (const tools::SentPlan& sp : r.node.plans()) {
    sent += sp.steps.size();
    CHECK_EQUAL(0, sp.answer);
  }
  CHECK_EQUAL(19u, sent);
  CHECK_EQUAL(r.node.plans().size(), check_all_assembled(r));
  CHECK_EQUAL(0, r.controller.queue().count());  // the plan ended: standing on the last two feet
  DOUBLES_EQUAL(b.x, r.controller.queue().foot(b.foot).x, 0.5e-4);
}

TEST(PlannerNode, StartStopSendsTheSecondWalkAtActiveStepFromAnEmptyQueue) {
  PlannerConfig p = scenario(PlannerScenario::StartStop);
  p.steps = 4;
  p.pause = 1.5;
  const GaitParams<double> g;
  Rig r(p, g, 4.0);
  r.run(4.0);
  const auto& plans = r.node.plans();
  CHECK_EQUAL(2u, plans.size());
  CHECK(plans[1].kind == PlanKind::Walk);
  CHECK_EQUAL(6, plans[1].first_index);  // after 4 steps and the closing step
  // Standing: walk 1 ends at 0.25 + 5 x 0.15 = 1.0 s; walk 2 starts 1.5 s later, sent
  // restart_lead (1 s) ahead.
  CHECK_EQUAL(2500, plans[1].start_ms);
  CHECK_EQUAL(150, plans[1].tick_sent);
  CHECK_EQUAL(2u, check_all_assembled(r));
  CHECK_EQUAL(0, plans[1].answer);
  CHECK_EQUAL(0, r.controller.queue().count());
  CHECK_EQUAL(11, r.controller.queue().head_index());
}

TEST(PlannerNode, ReplanReplacesTheStepsFromTheNextButOne) {
  PlannerConfig p = scenario(PlannerScenario::Replan);
  p.steps = 20;
  p.event_at = 0.7;
  Rig r(p, GaitParams<double>{}, 2.0);
  r.run(2.0);
  const tools::SentPlan* re = nullptr;
  for (const tools::SentPlan& s : r.node.plans())
    if (s.kind == PlanKind::Replan) re = &s;
  CHECK(re != nullptr);
  CHECK_EQUAL(70, re->tick_sent);
  // The status read at 0.7 s is tick 0.69's: step 3 under way (0.55 .. 0.70), so r = 5.
  CHECK_EQUAL(5, re->first_index);
  CHECK_EQUAL(0, re->answer);
  DOUBLES_EQUAL(r.node.script().step(re->first_index - 1).x + 0.025, re->steps[0].x, 1e-12);
  // The queue holds the new steps.
  const auto& q = r.controller.queue();
  for (int i = 0; i < q.count(); ++i) {
    const std::int32_t idx = q.step(i).index;
    DOUBLES_EQUAL(r.node.script().step(idx).x, q.step(i).box.x, 0.5e-4);
  }
  check_all_assembled(r);
}

TEST(PlannerNode, RefusalScenariosGetTheQueuesAnswers) {
  const struct {
    PlannerScenario s;
    PlanKind kind;
    int answer;
  } cases[] = {{PlannerScenario::Late, PlanKind::Late, 2}, {PlannerScenario::Overlap, PlanKind::Overlap, 1},
               {PlannerScenario::Partial, PlanKind::Partial, 3}};
  for (const auto& c : cases) {
    PlannerConfig p = scenario(c.s);
    p.steps = 20;
    Rig r(p, GaitParams<double>{}, 2.5);
    r.run(2.5);
    int seen = 0;
    for (const tools::SentPlan& s : r.node.plans()) {
      if (s.kind != c.kind) continue;
      ++seen;
      CHECK_EQUAL(c.answer, s.answer);
      CHECK_EQUAL(tools::expected_answer(c.kind), c.answer);
      CHECK_EQUAL(s.frames_planned - (c.kind == PlanKind::Partial ? 1 : 0), s.frames_sent);
    }
    CHECK_EQUAL(1, seen);
    // The walk goes on: every other plan accepted and the queue topped up after the refusal.
    for (const tools::SentPlan& s : r.node.plans())
      if (s.kind == PlanKind::Walk || s.kind == PlanKind::Append || s.kind == PlanKind::PartialNext)
        CHECK_EQUAL(0, s.answer);
    CHECK(r.controller.queue().count() > 0);
    check_all_assembled(r);
  }
}

TEST(PlannerNode, TimesOffTheMillisecondGridAreRefusedNamingTheKey) {
  GaitParams<double> g;
  g.T_ss = 0.1005;
  try {
    (void)tools::build_script(scenario(PlannerScenario::InPlace), g, 1.0);
    FAIL("accepted a 0.5 ms remainder");
  } catch (const tools::ScriptError& e) {
    STRCMP_EQUAL("gait.T_ss", e.key().c_str());
  }
}

// The [planner] keys (tools/sim sim_config.cpp): every one range-checked and named in its error,
// the table printed by to_toml only when it differs from the defaults, and read back the same.
TEST_GROUP(PlannerConfigKeys){
  void setup() override { MemoryLeakWarningPlugin::saveAndDisableNewDeleteOverloads(); }
  void teardown() override { MemoryLeakWarningPlugin::restoreNewDeleteOverloads(); }
};

namespace {
std::string config_error(const std::vector<std::string>& sets) {
  try {
    (void)sim::load_config("", sets);
  } catch (const sim::ConfigError& e) {
    return e.key() + " | " + e.what();
  }
  return "";
}
}  // namespace

TEST(PlannerConfigKeys, OutOfRangeValuesAreRefusedNamingTheKey) {
  const struct {
    const char* set;
    const char* key;
  } bad[] = {{"planner.scenario=sideways", "planner.scenario"}, {"planner.scenario=3", "planner.scenario"},
             {"planner.steps=0", "planner.steps"},               {"planner.steps=201", "planner.steps"},
             {"planner.steps=2.5", "planner.steps"},             {"planner.turn_radius=0.05", "planner.turn_radius"},
             {"planner.turn_radius=nan", "planner.turn_radius"}, {"planner.turn_angle=3.2", "planner.turn_angle"},
             {"planner.side_step=0.6", "planner.side_step"},     {"planner.pause=-1", "planner.pause"},
             {"planner.event_at=1e9", "planner.event_at"},       {"planner.replan_stride=inf", "planner.replan_stride"},
             {"planner.infeasible_offset=0", "planner.infeasible_offset"}, {"planner.settle=61", "planner.settle"},
             {"planner.speed=1", "planner.speed"}};
  for (const auto& b : bad) {
    const std::string e = config_error({b.set});
    CHECK_TEXT(e.rfind(std::string(b.key) + " | ", 0) == 0, (std::string(b.set) + " gave '" + e + "'").c_str());
  }
  STRCMP_EQUAL("", config_error({"planner.scenario=turn", "planner.turn_angle=-3.14", "planner.steps=200"}).c_str());
}

TEST(PlannerConfigKeys, TheTableRoundTripsAndIsAbsentByDefault) {
  CHECK(sim::to_toml(sim::load_config("", {})).find("[planner]") == std::string::npos);
  const sim::SimConfig a = sim::load_config("", {"planner.scenario=turn", "planner.turn_radius=0.8", "planner.settle=0.5"});
  const std::string text = sim::to_toml(a);
  CHECK(text.find("[planner]\nscenario = \"turn\"") != std::string::npos);
  sim_test::TempDir dir("planner_roundtrip");
  sim_test::write_file(dir.file("p.toml"), text);
  const sim::SimConfig b = sim::load_config(dir.file("p.toml"), {});
  STRCMP_EQUAL(text.c_str(), sim::to_toml(b).c_str());
  CHECK(b.planner.scenario == PlannerScenario::Turn);
  DOUBLES_EQUAL(0.8, b.planner.turn_radius, 0.0);
}
