// The state machine's table (firmware/include/cmpc_fw/loop_state.hpp), exhaustively: every state
// under every combination of the ten events (6 x 1024 transitions) against the table written out
// a second time as data (rows matched first to last), and the safety properties that the table
// must keep whatever its rows say.
#include <cstdint>
#include <cstdio>

#include "cmpc_fw/loop_state.hpp"

#include <CppUTest/TestHarness.h>

namespace fw = cmpc::fw;
namespace proto = cmpc::proto;
using fw::LoopState;

namespace {

constexpr std::uint16_t F = fw::kEventInputsFresh, S = fw::kEventStateFresh, T = fw::kEventStateTimedOut,
                        E = fw::kEventEnable, H = fw::kEventHeartbeatLost, D = fw::kEventDisable,
                        R = fw::kEventReset, O = fw::kEventOverruns, L = fw::kEventLatched,
                        C = fw::kEventStartCertified, G = fw::kEventPlannerGait, Q = fw::kEventStepsQueued,
                        P = fw::kEventPlannerAlive;
constexpr int kStates = proto::kLoopStateCount;
constexpr std::uint16_t kAllEvents = (1u << fw::kLoopEventCount) - 1;

constexpr std::uint8_t bit(LoopState s) { return static_cast<std::uint8_t>(1u << static_cast<int>(s)); }
constexpr std::uint8_t kAny = 0xFF;
constexpr std::uint8_t kWalking = bit(LoopState::Running) | bit(LoopState::Holding) | bit(LoopState::Standing) |
                                  bit(LoopState::Finishing);

// One row of the header's table: in one of `states`, with every event of `on` and none of `off`.
// `next` kSame: stays; `next_if_f` used instead of next when F is set (Disabled's row).
struct Row {
  std::uint8_t states;
  std::uint16_t on, off;
  int next;  // LoopState, or -1: the same state
  int next_if_f;
  std::uint8_t latch;
  bool clear;
};
constexpr int kSame = -1;
constexpr int kWalk = -2;  // the header's "walk": Running without G; with G Standing, Running or Finishing
constexpr int W = static_cast<int>(LoopState::WaitingForState), SB = static_cast<int>(LoopState::Standby),
              RU = static_cast<int>(LoopState::Running), HO = static_cast<int>(LoopState::Holding),
              SS = static_cast<int>(LoopState::SafeStop), DI = static_cast<int>(LoopState::Disabled);

constexpr Row kRows[] = {
    {kAny, D, 0, DI, DI, 0, false},
    {bit(LoopState::WaitingForState), F | E | C, L | H, kWalk, kWalk, 0, false},
    {bit(LoopState::WaitingForState), F | R, 0, SB, SB, 0, true},
    {bit(LoopState::WaitingForState), F, 0, SB, SB, 0, false},
    {bit(LoopState::WaitingForState), R, 0, kSame, kSame, 0, true},
    {bit(LoopState::Standby), R, F, W, W, 0, true},
    {bit(LoopState::Standby), 0, F, W, W, 0, false},
    {bit(LoopState::Standby), E | C, L | H, kWalk, kWalk, 0, false},
    {bit(LoopState::Standby), R, 0, kSame, kSame, 0, true},
    {kWalking, H, 0, SS, SS, proto::kLatchedHeartbeatLost, false},
    {kWalking, 0, E, SS, SS, proto::kLatchedEnableDropped, false},
    {kWalking, O, 0, SS, SS, proto::kLatchedOverruns, false},
    {kWalking, T, 0, SS, SS, proto::kLatchedStateLost, false},
    {kWalking, 0, S, HO, HO, 0, false},
    {kWalking, S, 0, kWalk, kWalk, 0, false},
    {bit(LoopState::SafeStop), R | F | E, H, kWalk, kWalk, 0, true},
    {bit(LoopState::Disabled), R | H, 0, W, SB, 0, true},
    {bit(LoopState::Disabled), H, 0, W, SB, 0, false},
    {bit(LoopState::Disabled), R, E, W, SB, 0, true},
    {bit(LoopState::Disabled), 0, E, W, SB, 0, false},
    {bit(LoopState::Disabled), R, 0, kSame, kSame, 0, true},
};

LoopState walk(std::uint16_t ev) {
  if (!(ev & G)) return LoopState::Running;
  if (!(ev & Q)) return LoopState::Standing;
  return (ev & P) ? LoopState::Running : LoopState::Finishing;
}

// SafeStop's rows that stay and latch what happens: H, O and T each add their cause.
std::uint8_t safe_stop_latch(std::uint16_t ev) {
  std::uint8_t l = 0;
  if (ev & H) l |= proto::kLatchedHeartbeatLost;
  if (ev & O) l |= proto::kLatchedOverruns;
  if (ev & T) l |= proto::kLatchedStateLost;
  return l;
}

fw::Transition expected(LoopState s, std::uint16_t ev) {
  for (const Row& r : kRows) {
    if ((r.states & bit(s)) == 0 || (ev & r.on) != r.on || (ev & r.off) != 0) continue;
    const int n = (ev & F) ? r.next_if_f : r.next;
    if (n == kWalk) return fw::Transition{walk(ev), r.latch, r.clear};
    return fw::Transition{n == kSame ? s : static_cast<LoopState>(n), r.latch, r.clear};
  }
  // No row: stays (SafeStop latches what it sees meanwhile).
  return fw::Transition{s, s == LoopState::SafeStop ? safe_stop_latch(ev) : std::uint8_t{0}, false};
}

}  // namespace

TEST_GROUP(LoopStateTable){};

TEST(LoopStateTable, EveryStateUnderEveryEventCombination) {
  int checked = 0;
  for (int si = 0; si < kStates; ++si) {
    const auto s = static_cast<LoopState>(si);
    for (std::uint16_t ev = 0; ev <= kAllEvents; ++ev) {
      const fw::Transition got = fw::next_state(s, ev);
      const fw::Transition want = expected(s, ev);
      if (got.next != want.next || got.latch != want.latch || got.clear_latched != want.clear_latched) {
        char msg[160];
        std::snprintf(msg, sizeof msg, "%s with events 0x%03x: got %s latch %u clear %d, table %s latch %u clear %d",
                      proto::to_string(s), ev, proto::to_string(got.next), got.latch, got.clear_latched,
                      proto::to_string(want.next), want.latch, want.clear_latched);
        FAIL(msg);
      }
      ++checked;
    }
  }
  LONGS_EQUAL(kStates * 8192, checked);
}

// Properties a robot relies on, whatever the rows: checked over every state and event set.
TEST(LoopStateTable, NoWalkWithoutAFreshEnableAndEveryLossStops) {
  for (int si = 0; si < kStates; ++si) {
    const auto s = static_cast<LoopState>(si);
    for (std::uint16_t ev = 0; ev <= kAllEvents; ++ev) {
      const fw::Transition t = fw::next_state(s, ev);
      const bool latched_after = t.clear_latched ? t.latch != 0 : ((ev & L) != 0 || t.latch != 0);
      // Entering Running from a state that sends nothing, or from a safe stop: fresh inputs, a
      // live enable and nothing latched; a first start (not the reset of a safe stop) also a
      // certified start.
      const bool walks_now = fw::walking_state(t.next), walked = fw::walking_state(s) || s == LoopState::Holding;
      if (walks_now && !walked) {
        CHECK((ev & F) && (ev & E) && !(ev & H) && !latched_after);
        if (s != LoopState::SafeStop) CHECK(ev & C);
      }
      // An uncertified start (policy refuse, or a wait past max_wait) never leaves the states
      // that send no setpoint, whatever else happens -- except through a safe stop's reset, which
      // needs a walk that was running.
      if (!(ev & C) && !fw::sends_setpoint(s)) CHECK(!fw::sends_setpoint(t.next));
      // A Disable always wins.
      if (ev & D) CHECK(t.next == LoopState::Disabled);
      // Walking with the heartbeat lost, the enable withdrawn, overruns or the state timed out: a safe stop.
      if (walked && !(ev & D) &&
          ((ev & H) || !(ev & E) || (ev & O) || (ev & T)))
        CHECK(t.next == LoopState::SafeStop);
      // A safe stop is left only by a Disable or a reset with fresh inputs and a live enable.
      if (s == LoopState::SafeStop && t.next != LoopState::SafeStop)
        CHECK((ev & D) || ((ev & R) && (ev & F) && (ev & E) && !(ev & H)));
      // Disabled is left only once the enable is withdrawn.
      if (s == LoopState::Disabled && t.next != LoopState::Disabled) CHECK(!(ev & E) || (ev & H));
      // Setpoints in Running, Holding, SafeStop, Standing and Finishing only.
      CHECK(fw::sends_setpoint(t.next) == (t.next == LoopState::Running || t.next == LoopState::Holding ||
                                            t.next == LoopState::SafeStop || t.next == LoopState::Standing ||
                                            t.next == LoopState::Finishing));
      // The configured gait never stands or finishes; a planner's gait walks only queued steps, and
      // walks on past the planner's silence only as Finishing.
      if (!(ev & G)) CHECK(t.next != LoopState::Standing && t.next != LoopState::Finishing);
      if ((ev & G) && t.next == LoopState::Running) CHECK((ev & Q) && (ev & P));
      if (t.next == LoopState::Finishing) CHECK((ev & G) && (ev & Q) && !(ev & P));
    }
  }
}

TEST(LoopStateTable, StateNamesOnTheWire) {
  STRCMP_EQUAL("waiting_for_state", proto::to_string(LoopState::WaitingForState));
  STRCMP_EQUAL("safe_stop", proto::to_string(LoopState::SafeStop));
  STRCMP_EQUAL("disabled", proto::to_string(LoopState::Disabled));
  STRCMP_EQUAL("unknown", proto::to_string(static_cast<LoopState>(9)));
}

// The start policy's gate: an enable with fresh inputs starts the walk only when the start is
// certified (policy none, a certified tick 0, or a wait within max_wait); otherwise it stays put.
TEST(LoopStateTable, AnUncertifiedStartStaysInStandby) {
  CHECK(fw::next_state(LoopState::Standby, F | S | E).next == LoopState::Standby);
  CHECK(fw::next_state(LoopState::WaitingForState, F | S | E).next == LoopState::Standby);
  CHECK(fw::next_state(LoopState::Standby, F | S | E | C).next == LoopState::Running);
  CHECK(fw::next_state(LoopState::WaitingForState, F | S | E | C).next == LoopState::Running);
  // A safe stop's reset resumes the walk it stopped: no new certificate asked.
  CHECK(fw::next_state(LoopState::SafeStop, F | S | E | R).next == LoopState::Running);
}
