#include "cmpc_tools/planner_node.hpp"

#include <algorithm>
#include <cmath>

#include "cmpc/footstep_queue.hpp"


namespace cmpc::tools {

const char* to_string(PlanKind k) {
  switch (k) {
    case PlanKind::Walk: return "walk";
    case PlanKind::Append: return "append";
    case PlanKind::Replan: return "replan";
    case PlanKind::Late: return "late";
    case PlanKind::Partial: return "partial";
    case PlanKind::PartialNext: return "partial_next";
    case PlanKind::Overlap: return "overlap";
    case PlanKind::Infeasible: return "infeasible";
  }
  return "unknown";
}

int expected_answer(PlanKind k) {
  switch (k) {
    case PlanKind::Late: return static_cast<int>(PlanStatus::Late);
    case PlanKind::Partial: return static_cast<int>(PlanStatus::Inconsistent);
    case PlanKind::Overlap: return static_cast<int>(PlanStatus::InSingleStance);
    case PlanKind::Infeasible: return static_cast<int>(PlanStatus::Infeasible);
    default: return -1;
  }
}

PlannerNode::PlannerNode(const proto::ProtocolConfig& protocol, hal::CanBus& bus, const PlannerScript& script)
    : bus_(bus), protocol_(protocol), rx_(protocol), script_(script) {}

std::int64_t PlannerNode::clock_ms(std::int64_t now_ns) const {
  if (!has_status_) return -1;
  const std::int64_t since = now_ns > status_rx_ns_ ? now_ns - status_rx_ns_ : 0;
  return std::llround(status_.plan_clock_s * 1e3) + since / 1000000;
}

std::int32_t PlannerNode::active_step() const {
  // ActiveStep travels mod 65536: the index nearest the last queued one.
  const auto d = static_cast<std::int16_t>(
      static_cast<std::uint16_t>(status_.active_step - static_cast<std::uint16_t>(queued_last_)));
  return queued_last_ + d;
}

std::uint8_t PlannerNode::next_id() {
  id_ = static_cast<std::uint8_t>(id_ % 15 + 1);  // 1..15: 0 is PlanStatus's id before any answer
  return id_;
}

void PlannerNode::poll(std::int64_t k, std::int64_t now_ns) {
  receive(k, now_ns);
  if (!heartbeat_sent_ || now_ns - last_heartbeat_ns_ >= kHeartbeatNs) {
    proto::PlannerHeartbeatMsg m;
    m.plan_id = id_;
    hal::CanFrame f;
    if (proto::encode(protocol_, m, tx_.take(proto::Message::PlannerHeartbeat), f) != proto::EncodeStatus::Ok)
      ++counters_.encode_failures;
    else if (send_frame(f))
      ++counters_.heartbeats;
    // On the schedule 0, 100, 200 ms, ... from the first (restarted after a gap of a period or more).
    last_heartbeat_ns_ = heartbeat_sent_ ? last_heartbeat_ns_ + kHeartbeatNs : now_ns;
    if (now_ns - last_heartbeat_ns_ >= kHeartbeatNs) last_heartbeat_ns_ = now_ns;
    heartbeat_sent_ = true;
  }
  if (split_rest_ >= 0) {
    SentPlan& p = plans_[static_cast<std::size_t>(split_rest_)];
    send_frames(p, 1, p.frames_planned);
    split_rest_ = -1;
    return;
  }
  if (blocked(now_ns)) return;
  decide(k, now_ns);
}

void PlannerNode::receive(std::int64_t k, std::int64_t now_ns) {
  hal::TimestampedFrame f;
  for (int budget = 0; budget < kReceiveBudget; ++budget) {
    if (bus_.receive(f) != hal::ReceiveResult::Frame) break;
    proto::DecodedFrame d;
    if (!rx_.receive(f, d).usable()) {
      ++counters_.rx_rejected;
      continue;
    }
    proto::PlanStatusMsg st;
    if (!proto::unpack(d, st)) continue;  // the other nodes' traffic
    status_ = st;
    status_rx_ns_ = f.rx_time_ns;
    has_status_ = true;
    ++counters_.statuses;
    take_answer(k, now_ns);  // each status in turn: a later one may answer the next plan
  }
  rx_.poll(now_ns);
}

// The status names the last plan the controller answered: the open plan with that id gets it.
void PlannerNode::take_answer(std::int64_t k, std::int64_t now_ns) {
  if (status_.answer == proto::kPlanAnswerNone) return;
  for (SentPlan& p : plans_) {
    if (!p.open || p.plan_id != status_.plan_id) continue;
    p.open = false;
    p.answer = status_.answer;
    p.answer_tick = k;
    if (p.answer == static_cast<std::uint8_t>(PlanStatus::Accepted)) {
      accept(p);
    } else if (p.kind == PlanKind::Walk || p.kind == PlanKind::Append) {
      retry_after_ns_ = now_ns + kRetryNs;  // sent again (a walk not taken yet stays unsent)
      ++counters_.retries;
    }
    return;
  }
}

void PlannerNode::accept(const SentPlan& p) {
  const auto count = static_cast<std::int32_t>(p.steps.size());
  if (p.kind == PlanKind::Walk) walk_sent_ = true;
  if (p.kind == PlanKind::Replan && !tail_.empty()) {
    // The whole new tail becomes the script; what did not fit is appended later.
    script_.steps.resize(static_cast<std::size_t>(p.first_index - 1));
    script_.steps.insert(script_.steps.end(), tail_.begin(), tail_.end());
  } else if (p.kind != PlanKind::Walk && p.kind != PlanKind::Append && count > 0) {
    // A plan meant to be refused but accepted: the controller walks it, so the script follows it
    // (later steps shifted by its change of end time), and the appends still join.
    const std::int64_t delta = p.steps.back().end_ms() - script_.step(p.first_index + count - 1).end_ms();
    for (std::int32_t i = 0; i < count; ++i) script_.steps[static_cast<std::size_t>(p.first_index - 1 + i)] = p.steps[static_cast<std::size_t>(i)];
    for (std::size_t i = static_cast<std::size_t>(p.first_index - 1 + count); i < script_.steps.size(); ++i)
      script_.steps[i].start_ms += delta;
  }
  if (count > 0) queued_last_ = p.first_index + count - 1;
}

bool PlannerNode::blocked(std::int64_t now_ns) {
  bool waiting = false;
  for (SentPlan& p : plans_) {
    if (!p.open) continue;
    if (now_ns - p.sent_ns > kAnswerTimeoutNs) {
      p.open = false;
      ++counters_.unanswered;
      continue;
    }
    waiting = waiting || p.blocks;
  }
  return waiting;
}

std::vector<ScriptStep> PlannerNode::script_range(std::int32_t first, std::int32_t last) const {
  std::vector<ScriptStep> out;
  for (std::int32_t i = first; i <= last && script_.has(i); ++i) out.push_back(script_.step(i));
  return out;
}

void PlannerNode::decide(std::int64_t k, std::int64_t now_ns) {
  if (script_.steps.empty() || walk_ >= script_.walk_starts.size()) return;
  const auto first_of_walk = static_cast<std::int32_t>(script_.walk_starts[walk_] + 1);
  const std::int32_t last = script_.walk_last(walk_);
  if (!walk_sent_) {
    if (now_ns < retry_after_ns_) return;
    const std::int64_t lead = std::llround(script_.config.restart_lead * 1e3);
    if (walk_ > 0) {
      // A later walk starts from standing: the queue is empty and the start restart_lead ahead.
      if (!has_status_ || status_.steps_left != 0) return;
      if (clock_ms(now_ns) < script_.step(first_of_walk).start_ms - lead) return;
    }
    // A walk sent again after a refusal starts restart_lead from now (its steps and the later
    // walks' moved by as much): the same start would be late.
    if (has_status_ && clock_ms(now_ns) + lead > script_.step(first_of_walk).start_ms) {
      const std::int64_t shift = clock_ms(now_ns) + lead - script_.step(first_of_walk).start_ms;
      for (std::size_t i = static_cast<std::size_t>(first_of_walk - 1); i < script_.steps.size(); ++i)
        script_.steps[i].start_ms += shift;
    }
    const std::int32_t n = std::min(last - first_of_walk + 1, kQueueCapacity);
    send_plan(PlanKind::Walk, k, now_ns, first_of_walk, script_.step(first_of_walk).start_ms,
              script_range(first_of_walk, first_of_walk + n - 1));
    return;
  }
  if (!has_status_) return;
  if (script_.event_ms >= 0 && !event_done_ && send_event(k, now_ns)) return;
  if (queued_last_ < last) {
    const int room = kQueueCapacity - static_cast<int>(status_.steps_left);
    if (room <= 0 || now_ns < retry_after_ns_) return;
    const std::int32_t to = std::min(last, queued_last_ + room);
    // Appended: it starts where the last queued step's double stance ends.
    send_plan(PlanKind::Append, k, now_ns, queued_last_ + 1, script_.step(queued_last_).end_ms(),
              script_range(queued_last_ + 1, to));
    return;
  }
  if (walk_ + 1 < script_.walk_starts.size()) {
    ++walk_;
    walk_sent_ = false;
  }
}

// The scenario's event once the plan clock reaches it: false while its condition waits.
bool PlannerNode::send_event(std::int64_t k, std::int64_t now_ns) {
  const std::int64_t clock = clock_ms(now_ns);
  if (clock < script_.event_ms && !partial_next_) return false;
  const std::int32_t a = active_step();
  const std::int32_t r2 = a + 2;
  const bool ahead = status_.walking && r2 <= queued_last_;
  switch (script_.scenario) {
    case PlannerScenario::Replan: {
      if (!ahead) return false;
      tail_ = replan_tail(script_, r2);
      const int fit = kQueueCapacity - (r2 - a);
      if (tail_.empty() || fit <= 0) return false;
      std::vector<ScriptStep> sent(tail_.begin(), tail_.begin() + std::min<std::ptrdiff_t>(fit, static_cast<std::ptrdiff_t>(tail_.size())));
      send_plan(PlanKind::Replan, k, now_ns, r2, tail_.front().start_ms, sent);
      break;
    }
    case PlannerScenario::Late: {
      // Step a + 2 cannot have started by the tick that takes the plan; it claims a start 100 ms
      // in the past.
      if (!ahead) return false;
      std::vector<ScriptStep> steps = script_range(r2, queued_last_);
      const std::int64_t start = std::max<std::int64_t>(0, clock - 100);
      const std::int64_t shift = start - steps.front().start_ms;
      for (ScriptStep& s : steps) s.start_ms += shift;
      send_plan(PlanKind::Late, k, now_ns, r2, start, steps);
      break;
    }
    case PlannerScenario::Overlap: {
      // Step a's own plan again, sent while its swing foot is in the air (2 ms inside single stance).
      if (!status_.walking || !script_.has(a)) return false;
      const ScriptStep& s = script_.step(a);
      if (!(clock >= s.start_ms + 2 && clock + 2 < s.start_ms + s.t_ss_ms)) return false;
      send_plan(PlanKind::Overlap, k, now_ns, a, s.start_ms, script_range(a, queued_last_));
      break;
    }
    case PlannerScenario::Infeasible: {
      if (!ahead) return false;
      std::vector<ScriptStep> steps = script_range(r2, queued_last_);
      for (ScriptStep& s : steps) s.x += script_.config.infeasible_offset;
      send_plan(PlanKind::Infeasible, k, now_ns, r2, steps.front().start_ms, steps);
      break;
    }
    case PlannerScenario::Partial: {
      if (!ahead) return false;
      const std::vector<ScriptStep> steps = script_range(r2, queued_last_);
      if (!partial_next_) {
        // Every frame but the last (the end-of-plan timing): never whole.
        send_plan(PlanKind::Partial, k, now_ns, r2, steps.front().start_ms, steps, 1);
        partial_next_ = true;
        return true;  // event_done_ once the whole plan with the next id is out
      }
      // The same plan whole with a new id, its header a period ahead of its steps: the header
      // drops the partial plan (answered inconsistent), the steps complete the new one.
      send_plan(PlanKind::PartialNext, k, now_ns, r2, steps.front().start_ms, steps, 0, true);
      partial_next_ = false;
      break;
    }
    default: return false;
  }
  event_done_ = true;
  return true;
}

void PlannerNode::send_plan(PlanKind kind, std::int64_t k, std::int64_t now_ns, std::int32_t first,
                            std::int64_t start_ms, std::vector<ScriptStep> steps, int withhold, bool split) {
  SentPlan p;
  p.kind = kind;
  p.plan_id = next_id();
  p.first_index = first;
  p.start_ms = start_ms;
  p.steps = std::move(steps);
  p.tick_sent = k;
  p.sent_ns = now_ns;
  p.frames_planned = 1 + 2 * static_cast<int>(p.steps.size());
  p.blocks = kind != PlanKind::Partial;
  plans_.push_back(std::move(p));
  SentPlan& q = plans_.back();
  if (split) {
    send_frames(q, 0, 1);
    split_rest_ = static_cast<int>(plans_.size() - 1);
  } else {
    send_frames(q, 0, q.frames_planned - withhold);
  }
}

// Frame j of plan p: 0 the header, 1 + 2 i step i's placement, 2 + 2 i its timing.
void PlannerNode::send_frames(SentPlan& p, int from, int to) {
  const auto n = static_cast<int>(p.steps.size());
  for (int j = from; j < to; ++j) {
    if (j == 0) {
      proto::FootstepPlanHeaderMsg h;
      h.plan_id = p.plan_id;
      h.step_count = static_cast<std::uint8_t>(n);
      h.first_index = static_cast<std::uint16_t>(p.first_index & 0xFFFF);
      h.start_time_s = static_cast<double>(p.start_ms) * 1e-3;
      send_msg(p, h, proto::Message::FootstepPlanHeader);
      continue;
    }
    const int i = (j - 1) / 2;
    const ScriptStep& s = p.steps[static_cast<std::size_t>(i)];
    if ((j - 1) % 2 == 0) {
      proto::FootstepPlacementMsg m;
      m.plan_id = p.plan_id;
      m.step_number = static_cast<std::uint8_t>(i);
      m.left = s.foot == Foot::Left;
      m.x_m = s.x;
      m.y_m = s.y;
      send_msg(p, m, proto::Message::FootstepPlacement);
    } else {
      proto::FootstepTimingMsg m;
      m.plan_id = p.plan_id;
      m.step_number = static_cast<std::uint8_t>(i);
      m.single_stance_s = static_cast<double>(s.t_ss_ms) * 1e-3;
      m.double_stance_s = static_cast<double>(s.t_ds_ms) * 1e-3;
      m.yaw_rad = s.yaw;
      m.end_of_plan = i == n - 1;
      send_msg(p, m, proto::Message::FootstepTiming);
    }
  }
}

template <class Msg>
void PlannerNode::send_msg(SentPlan& p, const Msg& m, proto::Message id) {
  hal::CanFrame f;
  if (proto::encode(protocol_, m, tx_.take(id), f) != proto::EncodeStatus::Ok) {
    ++counters_.encode_failures;
    return;
  }
  if (send_frame(f)) ++p.frames_sent;
}

bool PlannerNode::send_frame(const hal::CanFrame& f) {
  if (bus_.send(f) == hal::SendResult::Sent) {
    ++counters_.frames_sent;
    return true;
  }
  ++counters_.send_failures;
  return false;
}

}  // namespace cmpc::tools
