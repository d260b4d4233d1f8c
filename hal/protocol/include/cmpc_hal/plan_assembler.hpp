// Assembles a footstep plan from its frames (FootstepPlanHeader, then per step FootstepPlacement
// and FootstepTiming, any order): a plan comes out only whole -- the header, both frames of every
// step 0 .. StepCount - 1, the end-of-plan marker on the last step and on no other -- never half of
// one (contract section 12). A frame of another plan id drops the partial plan and starts the new
// one; a frame that contradicts one already held for the same step, a step number at or past the
// header's count, or a misplaced end marker drops the plan (Inconsistent). Fixed size, no heap, O(1)
// per frame but for the completeness check, O(kMaxPlanSteps).
//
// The plan is kept as the wire carries it, in raw counts (0.1 mm, 1 ms, 1 mrad): 16 B a step,
// 264 B a plan, where SI doubles took 48 B a step. Each field reads as its SI double (WireValue:
// raw x scale + offset, the decoder's own arithmetic, so a field equals the DecodedFrame value it
// came from bit for bit). The assembler's plan is read in place: plan() after Complete.
#pragma once
#include <cstdint>

#include "cmpc_hal/can_protocol.hpp"

namespace cmpc::proto {

// A signal's value in raw counts (`Raw` holds the signal's whole range) that reads as its SI value:
// signal `Signal` of message `M` in the table, physical = raw x scale + offset.
template <typename Raw, Message M, std::size_t Signal>
struct WireValue {
  Raw raw = 0;
  constexpr double si() const {
    return static_cast<double>(raw) * signal(M, Signal).scale + signal(M, Signal).offset;
  }
  constexpr operator double() const { return si(); }  // NOLINT: reads as the SI value it is
};

struct AssembledStep {
  WireValue<std::int32_t, Message::FootstepPlacement, 3> x_m{};  // m, surface frame
  WireValue<std::int32_t, Message::FootstepPlacement, 4> y_m{};
  WireValue<std::int16_t, Message::FootstepTiming, 4> yaw_rad{};  // rad
  WireValue<std::uint16_t, Message::FootstepTiming, 2> single_stance_s{};  // s
  WireValue<std::uint16_t, Message::FootstepTiming, 3> double_stance_s{};
  bool left = false;  // the swing foot
};

struct AssembledPlan {
  std::uint8_t plan_id = 0;
  std::uint8_t count = 0;
  std::uint16_t first_index = 0;  // mod 65536
  WireValue<std::uint32_t, Message::FootstepPlanHeader, 3> start_time_s{};  // s, the plan clock
  AssembledStep steps[kMaxPlanSteps]{};  // steps[count..] are zero
};

enum class AssemblyStatus : std::uint8_t {
  Pending = 0,       // the frame was taken; the plan is not whole yet
  Complete = 1,      // plan() holds the whole plan (until the next add); the assembler is empty again
  Restarted = 2,     // a new plan id: the partial plan before it was dropped, this frame taken
  Inconsistent = 3,  // the frame contradicts the plan: the plan is dropped, the assembler empty
  NotAPlanFrame = 4, // another message: ignored
};

class PlanAssembler {
 public:
  // Takes one decoded, usable frame (ProtocolReceiver::receive's usable()).
  AssemblyStatus add(const DecodedFrame& f);
  // As add(f), and on Complete copies the plan to `out` (untouched otherwise). Kept for callers
  // that hold their own copy; plan() reads the same plan without one.
  AssemblyStatus add(const DecodedFrame& f, AssembledPlan& out);
  // The whole plan, valid from an add() that returned Complete until the next add() or reset();
  // at any other time it holds a plan being assembled (not to be used).
  const AssembledPlan& plan() const { return plan_; }
  void reset();
  bool active() const { return active_; }

 private:
  bool take_header(const DecodedFrame& f);
  bool take_placement(const DecodedFrame& f);
  bool take_timing(const DecodedFrame& f);
  bool complete() const;
  static bool has(std::uint16_t mask, std::uint8_t i) { return ((mask >> i) & 1u) != 0; }

  AssembledPlan plan_{};
  std::uint16_t placed_ = 0;  // bit i: step i's placement held
  std::uint16_t timed_ = 0;   // bit i: step i's timing held
  std::uint16_t end_ = 0;     // bit i: step i's timing carries the end-of-plan marker
  bool active_ = false;
  bool have_header_ = false;
};
static_assert(kMaxPlanSteps <= 16, "PlanAssembler keeps one bit per step in 16 bits");

}  // namespace cmpc::proto
