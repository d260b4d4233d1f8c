// The planner node of the host tools (issue 18): it owns a scripted scenario (planner_script.hpp)
// and sends it to the controller over a CAN bus as footstep plans -- FootstepPlanHeader, then per
// step FootstepPlacement and FootstepTiming (proto::encode, one alive counter per message as
// plant_link.hpp keeps them) -- with a PlannerHeartbeat every 100 ms. It reads the controller's
// PlanStatus (every period while the gait comes from a planner) for the plan clock, ActiveStep,
// StepsLeft and the answers, and extends the queue ahead as the robot walks: append plans
// (FirstIndex = last queued + 1, StartTime = the end of the last queued step's double stance, on
// the 1 ms grid), never more than kQueueCapacity steps queued. One plan is in flight at a time
// (the next waits for its answer, or kAnswerTimeoutNs). Host tools only (std::vector).
//
// Call poll(k, now) once per period before the plant's burst: in lock-step (cmpc-sil) the frames
// it sends reach the controller's tick k, whose PlanStatus the next poll reads.
#pragma once
#include <cstdint>
#include <vector>

#include "cmpc_hal/can_bus.hpp"
#include "cmpc_hal/can_protocol.hpp"
#include "cmpc_tools/planner_script.hpp"

namespace cmpc::tools {

// Why a plan was sent. The refusal scenarios' plans (Late, Partial, Overlap, Infeasible) are meant
// to be refused; PartialNext is the whole plan with a new id that follows a partial one.
enum class PlanKind : std::uint8_t { Walk, Append, Replan, Late, Partial, PartialNext, Overlap, Infeasible };
const char* to_string(PlanKind k);

// The answer a refusal scenario's plan must get (PlanStatus.Answer), or -1 when it must be accepted.
int expected_answer(PlanKind k);

constexpr std::uint8_t kNoAnswer = 0xFF;  // not answered (yet, or within kAnswerTimeoutNs)

struct SentPlan {
  PlanKind kind = PlanKind::Walk;
  std::uint8_t plan_id = 0;
  std::int32_t first_index = 0;
  std::int64_t start_ms = 0;       // StartTime, plan clock
  std::vector<ScriptStep> steps;   // as sent (before the wire's quantisation)
  std::int64_t tick_sent = 0;      // the poll's k that sent its first frame
  std::int64_t sent_ns = 0;
  int frames_planned = 0, frames_sent = 0;
  std::uint8_t answer = kNoAnswer;  // PlanStatus.Answer (proto::kPlanAnswerNames)
  std::int64_t answer_tick = -1;    // the poll's k that read it (the controller's tick k - 1)
  bool blocks = true;               // the next plan waits for this one's answer
  bool open = true;                 // an answer is still looked for (false: answered or given up)
};

struct PlannerCounters {
  std::uint64_t frames_sent = 0, send_failures = 0, encode_failures = 0;
  std::uint64_t heartbeats = 0;
  std::uint64_t statuses = 0;     // usable PlanStatus frames
  std::uint64_t rx_rejected = 0;  // frames failing decode or E2E
  std::uint64_t unanswered = 0;   // plans without an answer within kAnswerTimeoutNs
  std::uint64_t retries = 0;      // walk or append plans sent again after a refusal
};

class PlannerNode {
 public:
  static constexpr int kQueueCapacity = 16;             // the controller's FootstepQueue<.., 16>
  static constexpr std::int64_t kHeartbeatNs = 100000000;   // PlannerHeartbeat every 100 ms
  static constexpr std::int64_t kAnswerTimeoutNs = 200000000;  // a plan unanswered this long is given up
  static constexpr std::int64_t kRetryNs = 100000000;   // a refused walk/append plan is sent again after
  static constexpr int kReceiveBudget = 1024;           // frames read per poll at most

  PlannerNode(const proto::ProtocolConfig& protocol, hal::CanBus& bus, const PlannerScript& script);

  // One period, before the plant's burst of tick k at now_ns: reads the PlanStatus frames, sends
  // the heartbeat when due, then at most one plan (or the rest of a split one).
  void poll(std::int64_t k, std::int64_t now_ns);

  const std::vector<SentPlan>& plans() const { return plans_; }
  const PlannerScript& script() const { return script_; }  // as re-planned
  const PlannerCounters& counters() const { return counters_; }
  bool has_status() const { return has_status_; }
  const proto::PlanStatusMsg& status() const { return status_; }
  // The plan clock at now_ns from the latest PlanStatus (ms), or -1 before the first.
  std::int64_t clock_ms(std::int64_t now_ns) const;
  // The last step the controller has queued (accepted), 0 before any.
  std::int32_t queued_last() const { return queued_last_; }
  // ActiveStep of the latest PlanStatus, unwrapped against the script's indices.
  std::int32_t active_step() const;

 private:
  void receive(std::int64_t k, std::int64_t now_ns);
  void take_answer(std::int64_t k, std::int64_t now_ns);
  void accept(const SentPlan& p);
  bool blocked(std::int64_t now_ns);
  void decide(std::int64_t k, std::int64_t now_ns);
  bool send_event(std::int64_t k, std::int64_t now_ns);
  // Builds a plan of script steps [first, first + count) (or of `steps` when given) and sends it;
  // `withhold` frames at its end are not sent (Partial), `split` sends only the header now.
  void send_plan(PlanKind kind, std::int64_t k, std::int64_t now_ns, std::int32_t first, std::int64_t start_ms,
                 std::vector<ScriptStep> steps, int withhold = 0, bool split = false);
  void send_frames(SentPlan& p, int from, int to);
  bool send_frame(const hal::CanFrame& f);
  template <class Msg>
  void send_msg(SentPlan& p, const Msg& m, proto::Message id);
  std::vector<ScriptStep> script_range(std::int32_t first, std::int32_t last) const;
  std::uint8_t next_id();

  hal::CanBus& bus_;
  proto::ProtocolConfig protocol_;
  proto::SenderCounters tx_{};
  proto::ProtocolReceiver rx_;
  PlannerScript script_;
  std::vector<SentPlan> plans_;
  PlannerCounters counters_{};
  proto::PlanStatusMsg status_{};
  std::int64_t status_rx_ns_ = 0;
  bool has_status_ = false;
  std::int64_t last_heartbeat_ns_ = 0;
  bool heartbeat_sent_ = false;
  std::uint8_t id_ = 0;            // the plan id last used (0: none yet; ids cycle 1..15)
  std::int32_t queued_last_ = 0;   // the last step the controller accepted
  std::size_t walk_ = 0;           // the walk (script walk_starts entry) being queued
  bool walk_sent_ = false;         // walk_'s first plan accepted
  bool event_done_ = false;
  int split_rest_ = -1;            // plans_ entry whose frames after the header are still to send
  bool partial_next_ = false;      // the partial plan went out: the whole one with a new id is next
  std::vector<ScriptStep> tail_;   // the re-plan in flight's whole new tail (it may not all fit)
  std::int64_t retry_after_ns_ = 0;
};

}  // namespace cmpc::tools
