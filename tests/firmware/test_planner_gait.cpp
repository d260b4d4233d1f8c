// The gait from a planner (issue 18; control_loop.hpp, loop_state.hpp): the loop stands until a
// plan's steps are queued, walks them, stands at their end; every plan is answered in PlanStatus
// (accepted, or refused with its reason, the robot keeping its previous plan); a silent planner
// lets the robot finish what is queued and stand (Finishing), never walk further. The bench is a
// LIP plant on a surface at rest and a scripted planner on an in-memory bus, stepped tick by tick.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <type_traits>
#include <vector>

#include "cmpc_fw/control_loop.hpp"
#include "cmpc_hal/fake_clock.hpp"
#include "cmpc_hal/memory_bus.hpp"
#include "cmpc_tools/lip_plant.hpp"
#include "cmpc_tools/splitmix64.hpp"
#include "fw_test_support.hpp"

#include <CppUTest/TestHarness.h>

#include <CppUTest/MemoryLeakWarningPlugin.h>

namespace fw = cmpc::fw;
namespace hal = cmpc::hal;
namespace proto = cmpc::proto;
using cmpc::Axis;
using cmpc::Foot;
using cmpc::PlanStatus;
using fw::LoopState;
using Controller = cmpc::ContingencyAxisController<double, 100, 1>;

namespace {

constexpr double kDt = 0.01;  // s: the paper's T_c / N

// One step as the planner sends it.
struct Step {
  bool left = false;
  double x = 0.0, y = 0.0, yaw = 0.0;
  double t_ss = 0.1, t_ds = 0.05;
};
struct Plan {
  std::uint8_t id = 0;
  std::uint16_t first = 1;
  double start = 0.0;  // s, plan clock
  std::vector<Step> steps;
};

// The frames of a plan in the order a planner sends them: the header, then each step's placement
// and timing.
std::vector<hal::CanFrame> frames_of(const Plan& p, proto::SenderCounters& tx, const proto::ProtocolConfig& pc) {
  std::vector<hal::CanFrame> out;
  hal::CanFrame f;
  proto::FootstepPlanHeaderMsg h;
  h.plan_id = p.id;
  h.step_count = static_cast<std::uint8_t>(p.steps.size());
  h.first_index = p.first;
  h.start_time_s = p.start;
  CHECK(proto::encode(pc, h, tx.take(proto::Message::FootstepPlanHeader), f) == proto::EncodeStatus::Ok);
  out.push_back(f);
  for (std::size_t i = 0; i < p.steps.size(); ++i) {
    const Step& s = p.steps[i];
    proto::FootstepPlacementMsg pl;
    pl.plan_id = p.id;
    pl.step_number = static_cast<std::uint8_t>(i);
    pl.left = s.left;
    pl.x_m = s.x;
    pl.y_m = s.y;
    CHECK(proto::encode(pc, pl, tx.take(proto::Message::FootstepPlacement), f) == proto::EncodeStatus::Ok);
    out.push_back(f);
    proto::FootstepTimingMsg tm;
    tm.plan_id = p.id;
    tm.step_number = static_cast<std::uint8_t>(i);
    tm.single_stance_s = s.t_ss;
    tm.double_stance_s = s.t_ds;
    tm.yaw_rad = s.yaw;
    tm.end_of_plan = i + 1 == p.steps.size();
    CHECK(proto::encode(pc, tm, tx.take(proto::Message::FootstepTiming), f) == proto::EncodeStatus::Ok);
    out.push_back(f);
  }
  return out;
}

// A straight walk of n steps from the feet at y = +-0.05 (the paper's), stride 0.05 m, the right
// foot first, the last step closing beside the other foot.
Plan straight(std::uint8_t id, std::uint16_t first, double start, int n, double x0 = 0.0, bool close = true) {
  Plan p;
  p.id = id;
  p.first = first;
  p.start = start;
  for (int i = 0; i < n; ++i) {
    Step s;
    s.left = (first + i) % 2 == 0;  // step 1 swings the right foot (the configured first)
    const double x = x0 + 0.05 * (i + 1);
    s.x = close && i + 1 == n ? x0 + 0.05 * i : x;  // the closing step lands beside the other foot
    s.y = s.left ? 0.05 : -0.05;
    p.steps.push_back(s);
  }
  return p;
}

// The loop on an in-memory bus with a LIP plant at rest and a planner the test scripts.
template <typename Ctl>
class BenchT {
 public:
  explicit BenchT(bool start_enabled = true) {
    hc_ = cmpc_fw_test::paper({"scenario.kind=sine"});
    hc_.loop.gait_source = fw::GaitSource::Planner;
    hc_.loop.start_enabled = start_enabled;
    // A float controller's feasibility tolerance is float's (robot_config.hpp's feasibility_tol_for).
    if (std::is_same<typename Ctl::Scalar, float>::value)
      hc_.loop.solver.feasibility_tol = static_cast<double>(cmpc::default_feasibility_tol<float>());
    pc_ = hc_.loop.protocol;
    loop_ = std::make_unique<fw::ControlLoop<Ctl>>(bus_.node(0), clock_, clock_);
    status_ = loop_->configure(hc_.loop);
    omega_ = std::sqrt(hc_.loop.axis[0].model.g / hc_.loop.axis[0].model.l);
    rx_.configure(pc_);
    loop_->start_at(0);
    rx_.reset(0);
    const auto& q = loop_->queue();
    com_[0] = (q.foot(Foot::Left).x + q.foot(Foot::Right).x) / 2.0;
    com_[1] = (q.foot(Foot::Left).y + q.foot(Foot::Right).y) / 2.0;
  }

  fw::LoopStatus status() const { return status_; }
  fw::ControlLoop<Ctl>& loop() { return *loop_; }
  const proto::PlanStatusMsg& seen() const { return seen_; }
  std::int64_t k() const { return k_; }
  void send_later(const std::vector<hal::CanFrame>& f) { pending_.insert(pending_.end(), f.begin(), f.end()); }
  void send_plan(const Plan& p) { send_later(frames_of(p, tx_, pc_)); }
  std::vector<hal::CanFrame> plan_frames(const Plan& p) { return frames_of(p, tx_, pc_); }
  bool planner_alive = true;

  // One tick: the plant's frames and the planner's, then the loop's tick, then the plant moves
  // one period under the setpoint the loop sent and the test reads the controller's PlanStatus.
  const fw::TickReport& tick() {
    clock_.set(k_ * loop_->period_ns());
    for (int a = 0; a < 2; ++a) {
      proto::RobotStateMsg st;
      st.axis = a == 0 ? proto::Axis::X : proto::Axis::Y;
      st.com_position_m = com_[a];
      st.com_velocity_mps = vel_[a];
      put(st, a == 0 ? proto::Message::RobotStateX : proto::Message::RobotStateY);
    }
    put(proto::SurfaceAccelMsg{}, proto::Message::SurfaceAccel0);
    if (planner_alive && k_ % 10 == 0) put(proto::PlannerHeartbeatMsg{}, proto::Message::PlannerHeartbeat);
    for (const hal::CanFrame& f : pending_) CHECK(bus_.node(1).send(f) == hal::SendResult::Sent);
    pending_.clear();
    const fw::TickReport& r = loop_->step();
    for (int a = 0; a < 2; ++a) {
      const cmpc::tools::PlantState s = cmpc::tools::integrate_tick({com_[a], vel_[a]}, r.zmp[a], 0.0, kDt, 10,
                                                                   omega_, [](double) { return 0.0; });
      com_[a] = s.com;
      vel_[a] = s.com_vel;
    }
    read_status();
    ++k_;
    return r;
  }
  double com_vel(int a) const { return vel_[a]; }

 private:
  template <typename Msg>
  void put(const Msg& m, proto::Message id) {
    hal::CanFrame f;
    CHECK(proto::encode(pc_, m, tx_.take(id), f) == proto::EncodeStatus::Ok);
    CHECK(bus_.node(1).send(f) == hal::SendResult::Sent);
  }
  void read_status() {
    hal::TimestampedFrame f;
    while (bus_.node(1).receive(f) == hal::ReceiveResult::Frame) {
      proto::DecodedFrame d;
      if (!rx_.receive(f, d).usable()) continue;
      proto::PlanStatusMsg s;
      if (proto::unpack(d, s)) {
        seen_ = s;
        ++status_frames_;
      }
    }
  }

  cmpc::sil::HostConfig hc_;
  proto::ProtocolConfig pc_;
  hal::FakeClock clock_{0};
  hal::MemoryBus bus_{clock_, 2};
  std::unique_ptr<fw::ControlLoop<Ctl>> loop_;
  proto::SenderCounters tx_;
  proto::ProtocolReceiver rx_;
  proto::PlanStatusMsg seen_{};
  std::vector<hal::CanFrame> pending_;
  fw::LoopStatus status_ = fw::LoopStatus::BadSettings;
  double com_[2] = {0.0, 0.0}, vel_[2] = {0.0, 0.0};
  double omega_ = 1.0;
  std::int64_t k_ = 0;
  std::uint64_t status_frames_ = 0;
};
using Bench = BenchT<Controller>;

// The controller's setpoint (before the rate limit) inside the queue's region of the tick (slice 0), to 1e-9 m, on the ticks the
// controller solved hard.
template <typename B>
void check_zmp_in_region(B& b, const fw::TickReport& r) {
  if (!r.ran[0] || !r.ran[1]) return;
  if (r.outcome[0] != cmpc::TickOutcome::HardSolved || r.outcome[1] != cmpc::TickOutcome::HardSolved) return;
  const double t = static_cast<double>(r.k) * kDt;
  for (int a = 0; a < 2; ++a) {
    const auto box = b.loop().queue().region(static_cast<decltype(b.loop().queue().foot(Foot::Left).x)>(t),
                                             a == 0 ? Axis::X : Axis::Y);
    const double tol = sizeof(box.lo) == sizeof(float) ? 1e-5 : 1e-9;  // m
    CHECK(r.target[a] >= box.lo - tol && r.target[a] <= box.hi + tol);
  }
}

// The region of plan time t lies on the feet in contact then: the stance foot's box in single
// stance, else inside the two feet's bounding box (to 1e-12 m).
template <typename B>
void check_region_on_feet(B& b, double t) {
  const auto& q = b.loop().queue();
  int hint = 0;
  const cmpc::QueueLocation<double> l = q.locate(t, hint);
  cmpc::FootBox<double> p = q.foot(Foot::Left), r = q.foot(Foot::Right);
  if (l.phase == cmpc::QueuePhase::Single) p = r = q.stance_box(l.slot);
  if (l.phase == cmpc::QueuePhase::Double) {
    p = q.stance_box(l.slot);
    r = q.step(l.slot).box;
  }
  if (l.phase == cmpc::QueuePhase::Ended && q.count() > 0) {
    p = q.step(q.count() - 1).box;
    r = q.stance_box(q.count() - 1);
  }
  for (Axis a : {Axis::X, Axis::Y}) {
    const cmpc::Interval<double> box = q.region_at(l, a);
    const double lo = std::fmin(p.centre(a) - p.half(a), r.centre(a) - r.half(a));
    const double hi = std::fmax(p.centre(a) + p.half(a), r.centre(a) + r.half(a));
    CHECK(box.lo >= lo - 1e-12 && box.hi <= hi + 1e-12 && box.lo <= box.hi);
  }
}

}  // namespace

TEST_GROUP(PlannerGait){
  void setup() override { MemoryLeakWarningPlugin::saveAndDisableNewDeleteOverloads(); }
  void teardown() override { MemoryLeakWarningPlugin::restoreNewDeleteOverloads(); }
};

TEST(PlannerGait, StandsUntilAPlanWalksItAndStandsStillAtItsEnd) {
  Bench b;
  CHECK(b.status() == fw::LoopStatus::Ok);
  for (int i = 0; i < 20; ++i) {
    const fw::TickReport& r = b.tick();
    CHECK(r.state == LoopState::Standing);
    CHECK(r.setpoint_sent);
    check_zmp_in_region(b, r);
  }
  LONGS_EQUAL(proto::kPlanAnswerNone, b.seen().answer);
  LONGS_EQUAL(1, b.seen().active_step);
  LONGS_EQUAL(0, b.seen().steps_left);
  DOUBLES_EQUAL(0.19, b.seen().plan_clock_s, 1e-9);  // tick 19 is t = 0.19 s
  // Four steps, the first at t = 0.5 s: accepted in the tick whose frames complete it. (A first
  // step 0.1 s ahead is refused infeasible: the DCM cannot reach the stance foot in time.)
  b.send_plan(straight(1, 1, 0.5, 4));
  const fw::TickReport& first = b.tick();
  LONGS_EQUAL(0, b.seen().answer);
  LONGS_EQUAL(1, b.seen().plan_id);
  LONGS_EQUAL(4, b.seen().steps_left);
  CHECK(first.state == LoopState::Running);
  // Walked to its end (0.5 + 4 x 0.15 = 1.1 s), then standing.
  std::int64_t standing_from = -1;
  for (int i = 0; i < 300; ++i) {
    const fw::TickReport& r = b.tick();
    check_zmp_in_region(b, r);
    CHECK(r.state == LoopState::Running || r.state == LoopState::Standing);
    if (r.state == LoopState::Standing && standing_from < 0) standing_from = r.k;
    if (r.k >= 55 && r.k < 105) CHECK(b.seen().walking);
  }
  LONGS_EQUAL(110, standing_from);
  LONGS_EQUAL(0, b.seen().steps_left);
  LONGS_EQUAL(5, b.seen().active_step);
  CHECK_FALSE(b.seen().walking);
  // Still: 1.9 s after the plan's end the COM barely moves (the surface is at rest).
  for (int a = 0; a < 2; ++a) CHECK(std::fabs(b.com_vel(a)) < 1e-3);
  CHECK_EQUAL(1u, b.loop().counters().plans_accepted);
  CHECK_EQUAL(0u, b.loop().counters().plans_refused);
  CHECK_EQUAL(0u, b.loop().counters().safe_stop_entries);
}

TEST(PlannerGait, RefusedPlansSayWhyAndTheRobotKeepsItsPlan) {
  Bench b;
  for (int i = 0; i < 5; ++i) (void)b.tick();
  // Late: its first step would have started at 0.02 s, before now (0.05 s).
  b.send_plan(straight(1, 1, 0.02, 4));
  const fw::TickReport& late = b.tick();
  LONGS_EQUAL(static_cast<int>(PlanStatus::Late), b.seen().answer);
  CHECK(late.flags & fw::kFaultPlanRefused);
  LONGS_EQUAL(0, b.seen().steps_left);
  // Not the queue's next index (1): inconsistent.
  b.send_plan(straight(2, 3, 0.2, 4));
  (void)b.tick();
  LONGS_EQUAL(static_cast<int>(PlanStatus::Inconsistent), b.seen().answer);
  // Infeasible: the first step lands 1 m aside after 0.1 s of single stance.
  Plan far = straight(3, 1, 0.2, 2);
  far.steps[0].y = -1.0;
  b.send_plan(far);
  while (b.k() < 8) (void)b.tick();
  LONGS_EQUAL(static_cast<int>(PlanStatus::Infeasible), b.seen().answer);
  LONGS_EQUAL(0, b.seen().steps_left);
  // A good plan, then one that would replace the step under way (overlap): in_single_stance.
  b.send_plan(straight(4, 1, 0.4, 6));
  (void)b.tick();
  LONGS_EQUAL(0, b.seen().answer);
  while (b.k() < 45) (void)b.tick();  // step 1's single stance: [0.4, 0.5)
  b.send_plan(straight(5, 1, 0.45, 3));
  const fw::TickReport& overlap = b.tick();
  LONGS_EQUAL(static_cast<int>(PlanStatus::InSingleStance), b.seen().answer);
  LONGS_EQUAL(5, b.seen().plan_id);
  LONGS_EQUAL(6, b.seen().steps_left);  // the accepted plan is still the queue's
  CHECK(overlap.state == LoopState::Running);
  // Partial: plan 6's header and first placement only, then plan 7 (a re-plan from step 3 that
  // joins step 2's end, 0.7 s): plan 6 is answered inconsistent, then plan 7 accepted.
  std::vector<hal::CanFrame> partial = b.plan_frames(straight(6, 3, 0.7, 4, 0.10));
  partial.resize(2);
  b.send_later(partial);
  Plan replan = straight(7, 3, 0.7, 3, 0.10);
  b.send_plan(replan);
  (void)b.tick();
  LONGS_EQUAL(0, b.seen().answer);
  LONGS_EQUAL(7, b.seen().plan_id);
  CHECK_EQUAL(2u, b.loop().counters().plans_accepted);
  CHECK_EQUAL(5u, b.loop().counters().plans_refused);  // late, inconsistent, infeasible, overlap, partial
  LONGS_EQUAL(5, b.seen().steps_left);  // steps 1, 2 of plan 4 and plan 7's three
  // Full: 17 steps cannot be queued (the header's 5 bits carry at most 16, so the plan is
  // appended: 5 queued + 12 > 16).
  Plan big = straight(8, 6, 0.7 + 3 * 0.15, 12, 0.25);
  b.send_plan(big);
  (void)b.tick();
  LONGS_EQUAL(static_cast<int>(PlanStatus::Full), b.seen().answer);
  for (int i = 0; i < 200; ++i) check_zmp_in_region(b, b.tick());
  CHECK_EQUAL(0u, b.loop().counters().safe_stop_entries);
  CHECK(b.loop().state() == LoopState::Standing);
}

TEST(PlannerGait, APlanBeforeTheEnableIsNotChecked) {
  Bench b(false);  // no supervisor heartbeat: the loop stays in Standby
  for (int i = 0; i < 3; ++i) (void)b.tick();
  b.send_plan(straight(9, 1, 0.5, 2));
  const fw::TickReport& r = b.tick();
  CHECK(r.state == LoopState::Standby);
  CHECK_FALSE(r.setpoint_sent);
  LONGS_EQUAL(proto::kPlanAnswerNotWalking, b.seen().answer);
  LONGS_EQUAL(9, b.seen().plan_id);
}

TEST(PlannerGait, ASilentPlannerFinishesTheQueuedStepsAndStands) {
  Bench b;
  for (int i = 0; i < 5; ++i) (void)b.tick();
  b.send_plan(straight(1, 1, 0.4, 6));
  (void)b.tick();
  LONGS_EQUAL(0, b.seen().answer);
  b.planner_alive = false;  // last heartbeat at tick 0; timeout 300 ms
  std::int64_t finishing = -1, standing = -1;
  for (int i = 0; i < 200; ++i) {
    const fw::TickReport& r = b.tick();
    check_zmp_in_region(b, r);
    if (r.state == LoopState::Finishing && finishing < 0) finishing = r.k;
    if (r.state == LoopState::Standing && standing < 0) standing = r.k;
    CHECK(r.state != LoopState::SafeStop);
    if (r.k > 30) CHECK(r.flags & fw::kFaultPlannerStale);
  }
  LONGS_EQUAL(31, finishing);       // 0.31 s: the heartbeat of t = 0 is older than 300 ms
  LONGS_EQUAL(130, standing);       // the sixth step ends at 0.4 + 6 x 0.15 = 1.3 s
  CHECK(b.loop().counters().finishing_ticks == 99u);
  // The planner speaks again: back to walking its new plan.
  b.planner_alive = true;
  // The planner speaks again at 2.06 s (its first step at 2.5 s would be refused infeasible: the
  // robot stood where its last step left its DCM, on the right foot's side, too far from the left
  // foot to reach it in 0.44 s; at 2.7 s it can).
  b.send_plan(straight(2, 7, 2.7, 2, 0.25));
  for (int i = 0; i < 70; ++i) (void)b.tick();
  LONGS_EQUAL(0, b.seen().answer);
  CHECK(b.loop().state() == LoopState::Running);
}

// Random plans through a lossy bus: frames reordered within a plan, some dropped, some repeated.
// A plan is accepted only when every frame of it arrived; nothing crashes; the setpoint stays in
// the queue's region, which stays inside the feet in contact.
TEST(PlannerGait, RandomPlansOverALossyBusAreTakenOnlyWhole) {
  cmpc::tools::SplitMix64 rng(18);
  int whole_sent = 0, broken_sent = 0;
  std::uint64_t accepted_broken = 0, accepted = 0, refused = 0;
  for (int run = 0; run < 6; ++run) {
    Bench b;
    std::uint8_t id = 0;
    for (int n = 0; n < 40; ++n) {
      const proto::PlanStatusMsg s = b.seen();
      id = static_cast<std::uint8_t>((id + 1) & 15);
      const double now = static_cast<double>(b.k()) * kDt;
      const double start = std::round((now + 0.3 + 0.3 * rng.uniform()) * 1000.0) / 1000.0;
      Plan p = straight(id, s.active_step, start, 1 + static_cast<int>(rng.next() % 6));
      for (Step& st : p.steps) {
        st.x = b.loop().queue().foot(Foot::Left).x + 0.06 * (rng.uniform() - 0.3);
        st.yaw = 0.6 * (rng.uniform() - 0.5);
      }
      std::vector<hal::CanFrame> f = b.plan_frames(p);
      const bool drop = rng.uniform() < 0.3;
      // Within a plan: shuffled, and maybe one frame lost.
      for (std::size_t i = f.size(); i > 1; --i) std::swap(f[i - 1], f[rng.next() % i]);
      if (drop) f.erase(f.begin() + static_cast<long>(rng.next() % f.size()));
      (drop ? broken_sent : whole_sent) += 1;
      const std::uint64_t before = b.loop().counters().plans_accepted;
      b.send_later(f);
      for (int i = 0; i < 1 + static_cast<int>(rng.next() % 30); ++i) {
        const fw::TickReport& r = b.tick();
        check_zmp_in_region(b, r);
        check_region_on_feet(b, static_cast<double>(r.k) * kDt);
        CHECK(r.state != LoopState::SafeStop);
      }
      if (drop && b.loop().counters().plans_accepted != before) ++accepted_broken;
    }
    accepted += b.loop().counters().plans_accepted;
    refused += b.loop().counters().plans_refused;
  }
  std::printf("\n%d whole and %d broken plans sent: %llu accepted, %llu refused\n", whole_sent, broken_sent,
              static_cast<unsigned long long>(accepted), static_cast<unsigned long long>(refused));
  CHECK(accepted >= 20 && refused >= 40);  // both paths taken, not only one
  CHECK(whole_sent > 100 && broken_sent > 40);
  CHECK_EQUAL(0u, accepted_broken);
}

// A float controller (a board with a single-precision FPU) on a plan clock past 100 s, where float
// resolves 7.6e-6 s: a plan appended at the end of the previous one still joins it (the join
// tolerance grows with the type's resolution), and both are walked. At 100.338 s the queue's float
// sum t_0 + 4 (T_ss + T_ds) lands one ulp (7.6e-6 s) off the wire's 100.938 s: with a fixed 1e-6 s
// tolerance the append was refused inconsistent.
TEST(PlannerGait, AFloatControllerAppendsPlansLateInARun) {
  BenchT<cmpc::ContingencyAxisController<float, 100, 1>> b;
  CHECK(b.status() == fw::LoopStatus::Ok);
  while (b.k() < 10000) (void)b.tick();  // 100 s standing
  b.send_plan(straight(1, 1, 100.338, 4, 0.0, false));  // no closing step: the walk goes on
  (void)b.tick();
  LONGS_EQUAL(0, b.seen().answer);
  while (b.k() < 10060) (void)b.tick();
  b.send_plan(straight(2, 5, 100.938, 3, 0.20));  // appended: steps 5..7 from the end of step 4
  (void)b.tick();
  LONGS_EQUAL(0, b.seen().answer);
  LONGS_EQUAL(2, b.seen().plan_id);
  for (int i = 0; i < 150; ++i) {
    const fw::TickReport& r = b.tick();
    check_zmp_in_region(b, r);
    CHECK(r.state == LoopState::Running || r.state == LoopState::Standing);
  }
  CHECK(b.loop().state() == LoopState::Standing);  // ended at 101.388 s
  LONGS_EQUAL(8, b.seen().active_step);
}
