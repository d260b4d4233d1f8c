#include "cmpc_tools/planner_script.hpp"

#include <cmath>
#include <limits>

#include "cmpc/straight_walk_planner.hpp"
#include "cmpc_tools/checked_number.hpp"

namespace cmpc::tools {

namespace {

constexpr std::int64_t kMaxMs = 3600LL * 1000;  // an hour of plan clock

double nominal_y(const GaitParams<double>& g, Foot f) { return f == Foot::Right ? -g.s_y / 2.0 : g.s_y / 2.0; }

// The centre line's pose at arc length L: a straight line along x (radius 0) or an arc of the
// given radius turning left (sign +1) or right (-1) from heading 0 at the origin.
struct Pose {
  double x = 0.0, y = 0.0, heading = 0.0;
};
Pose along(double L, double radius, int sign) {
  if (radius <= 0.0) return Pose{L, 0.0, 0.0};
  const double th = L / radius;
  return Pose{radius * std::sin(th), sign * radius * (1.0 - std::cos(th)), sign * th};
}

struct Timing {
  std::int64_t t_ss_ms = 0, t_ds_ms = 0, init_ms = 0;
  std::int64_t period() const { return t_ss_ms + t_ds_ms; }
};

// Appends the step with the next index: swing foot from the straight walk's alternation, landing
// beside the centre line's pose (the foot's own side, half the step width out), yaw the heading.
void add_step(PlannerScript& s, const ZmpRegionPlan<double>& plan, const Timing& t, std::int64_t start_ms,
              const Pose& p, double y_shift = 0.0) {
  ScriptStep st;
  st.index = s.last_index() + 1;
  st.foot = plan.swing_foot(st.index);
  const double lateral = nominal_y(s.gait, st.foot);
  st.x = p.x - lateral * std::sin(p.heading);
  st.y = p.y + lateral * std::cos(p.heading) + y_shift;
  st.yaw = p.heading;
  st.start_ms = start_ms;
  st.t_ss_ms = t.t_ss_ms;
  st.t_ds_ms = t.t_ds_ms;
  s.steps.push_back(st);
}

// Steps at the end of a walk whose strides shrink (kStopRamp / (kStopRamp + 1) of s_x, ...,
// 1 / (kStopRamp + 1)): a walk stopped at full stride leaves the DCM past the last foot's box
// (the paper's 2 cm feet: the closed form says so, and the robot then stands outside its support).
constexpr int kStopRamp = 3;

// The strides of a walk of `count` steps of `stride`, the last kStopRamp shrinking.
std::vector<double> stop_strides(int count, double stride) {
  const int ramp = count < kStopRamp ? count : kStopRamp;
  std::vector<double> d;
  for (int j = 0; j < count; ++j) {
    const int left = count - j;  // this step and the ones after it
    d.push_back(left <= ramp ? stride * static_cast<double>(left) / static_cast<double>(ramp + 1) : stride);
  }
  return d;
}

// A walk of `count` steps along the centre line from arc length x0 (stop_strides of s_x, scaled to
// add up to `length` when it is finite), then a closing step: the other foot lands beside the last.
void add_walk(PlannerScript& s, const ZmpRegionPlan<double>& plan, const Timing& t, std::int64_t start_ms, int count,
              double x0, double radius, int sign, double length) {
  s.walk_starts.push_back(s.steps.size());
  std::vector<double> d = stop_strides(count, s.gait.s_x);
  double sum = 0.0;
  for (double v : d) sum += v;
  const double scale = std::isfinite(length) && sum > 0.0 ? length / sum : 1.0;
  double L = 0.0;
  for (int j = 0; j < count; ++j) {
    L = j + 1 == count && std::isfinite(length) ? length : L + d[static_cast<std::size_t>(j)] * scale;
    add_step(s, plan, t, start_ms + j * t.period(), along(x0 + L, radius, sign));
  }
  add_step(s, plan, t, start_ms + count * t.period(), along(x0 + L, radius, sign));
}

}  // namespace

std::size_t PlannerScript::walk_of(std::int32_t index) const {
  std::size_t w = 0;
  for (std::size_t i = 0; i < walk_starts.size(); ++i)
    if (walk_starts[i] + 1 <= static_cast<std::size_t>(index)) w = i;
  return w;
}

std::int32_t PlannerScript::walk_last(std::size_t walk) const {
  if (walk + 1 < walk_starts.size()) return static_cast<std::int32_t>(walk_starts[walk + 1]);
  return last_index();
}

std::int64_t grid_ms(const std::string& key, double seconds) {
  std::int64_t ms = 0;
  try {
    ms = scaled_integer<std::int64_t>(key, seconds, 1e3, 0, kMaxMs);
  } catch (const NumberError& e) {
    throw ScriptError(key, e.problem());
  }
  if (!(std::fabs(static_cast<double>(ms) * 1e-3 - seconds) <= 1e-9))
    throw ScriptError(key, "must be a whole number of ms with a planner (the plan messages carry 1 ms), got " +
                               number_text(seconds));
  return ms;
}

PlannerScript build_script(const PlannerConfig& p, const GaitParams<double>& gait, double run_until_s) {
  PlannerScript s;
  s.scenario = p.scenario;
  s.gait = gait;
  s.config = p;
  if (p.scenario == PlannerScenario::None) return s;
  ZmpRegionPlan<double> plan;
  if (plan.configure(gait) != Status::Ok) throw ScriptError("gait", "the gait does not configure");
  Timing t;
  t.t_ss_ms = grid_ms("gait.T_ss", gait.T_ss);
  t.t_ds_ms = grid_ms("gait.T_ds", gait.T_ds);
  t.init_ms = grid_ms("gait.T_init", gait.T_init);
  if (t.t_ss_ms < 1) throw ScriptError("gait.T_ss", "must be at least 1 ms with a planner");
  const double straight = std::numeric_limits<double>::infinity();  // a walk of no set length
  switch (p.scenario) {
    case PlannerScenario::None: break;
    case PlannerScenario::Straight: {
      // Section 5's walk through core's straight_walk_step: the same landings and swing feet.
      s.walk_starts.push_back(0);
      const bool forever = gait.plan_end == PlanEnd::Continue;
      for (int i = 1; forever || i <= gait.steps; ++i) {
        double offset = 0.0;
        const Footstep<double> f = straight_walk_step(plan, i, offset);
        ScriptStep st;
        st.index = i;
        st.foot = f.foot;
        st.x = f.box.x;
        st.y = f.box.y;
        st.start_ms = t.init_ms + (i - 1) * t.period();
        st.t_ss_ms = t.t_ss_ms;
        st.t_ds_ms = t.t_ds_ms;
        if (forever && static_cast<double>(st.start_ms) * 1e-3 > run_until_s) break;
        s.steps.push_back(st);
        if (st.start_ms > kMaxMs) throw ScriptError("run.duration", "gives a plan of more than an hour");
      }
      break;
    }
    case PlannerScenario::Turn: {
      if (!(gait.s_x > 0.0)) throw ScriptError("gait.s_x", "must be > 0 for the turn scenario (the step along the arc)");
      // Strides of about s_x (the last kStopRamp shrinking), scaled to end exactly at the angle.
      const double length = std::fabs(p.turn_angle) * p.turn_radius;
      const int count = static_cast<int>(std::ceil(length / gait.s_x + kStopRamp / 2.0 - 1e-9));
      if (count < 1) throw ScriptError("planner.turn_angle", "gives no step (|angle| * radius < gait.s_x)");
      if (count > PlannerLimits::kStepsMax)
        throw ScriptError("planner.turn_angle", "gives " + std::to_string(count) + " steps; at most " +
                                                    std::to_string(PlannerLimits::kStepsMax));
      add_walk(s, plan, t, t.init_ms, count, 0.0, p.turn_radius, p.turn_angle >= 0.0 ? 1 : -1, length);
      break;
    }
    case PlannerScenario::SideStep:
    case PlannerScenario::InPlace: {
      // Each foot's c-th step lands c side steps out (in place: where it stands); an even count,
      // so that the feet end side by side.
      s.walk_starts.push_back(0);
      const int count = p.steps + (p.steps % 2);
      const double d = p.scenario == PlannerScenario::SideStep ? p.side_step : 0.0;
      for (int j = 1; j <= count; ++j)
        add_step(s, plan, t, t.init_ms + (j - 1) * t.period(), Pose{}, static_cast<double>((j + 1) / 2) * d);
      break;
    }
    case PlannerScenario::StartStop: {
      add_walk(s, plan, t, t.init_ms, p.steps, 0.0, 0.0, 1, straight);
      const std::int64_t pause_ms = grid_ms("planner.pause", p.pause);
      if (pause_ms <= grid_ms("planner.restart_lead", p.restart_lead))
        throw ScriptError("planner.pause", "must be longer than planner.restart_lead (the second walk is sent that far ahead)");
      add_walk(s, plan, t, s.steps.back().end_ms() + pause_ms, p.steps, s.steps.back().x, 0.0, 1, straight);
      break;
    }
    case PlannerScenario::Replan:
    case PlannerScenario::Late:
    case PlannerScenario::Partial:
    case PlannerScenario::Overlap:
    case PlannerScenario::Infeasible:
      add_walk(s, plan, t, t.init_ms, p.steps, 0.0, 0.0, 1, straight);
      s.event_ms = grid_ms("planner.event_at", p.event_at);
      break;
  }
  return s;
}

std::vector<ScriptStep> replan_tail(const PlannerScript& s, std::int32_t r) {
  std::vector<ScriptStep> out;
  if (r < 2 || !s.has(r)) return out;
  ZmpRegionPlan<double> plan;
  if (plan.configure(s.gait) != Status::Ok) return out;
  const std::int32_t last = s.walk_last(s.walk_of(r));
  const ScriptStep& before = s.step(r - 1);
  const std::int64_t period = before.t_ss_ms + before.t_ds_ms;
  // The new walk's strides (the last kStopRamp shrinking), then the closing step beside the last.
  const std::vector<double> d = stop_strides(static_cast<int>(last - r), s.config.replan_stride);
  double x = before.x;
  for (std::int32_t i = r; i <= last; ++i) {
    ScriptStep st;
    st.index = i;
    st.foot = plan.swing_foot(i);
    if (i < last) x += d[static_cast<std::size_t>(i - r)];
    st.x = x;
    st.y = nominal_y(s.gait, st.foot);
    st.start_ms = s.step(r).start_ms + (i - r) * period;
    st.t_ss_ms = before.t_ss_ms;
    st.t_ds_ms = before.t_ds_ms;
    out.push_back(st);
  }
  return out;
}

}  // namespace cmpc::tools
