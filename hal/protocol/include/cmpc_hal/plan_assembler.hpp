// Assembles a footstep plan from its frames (FootstepPlanHeader, then per step FootstepPlacement
// and FootstepTiming, any order): a plan comes out only whole -- the header, both frames of every
// step 0 .. StepCount - 1, the end-of-plan marker on the last step and on no other -- never half of
// one (contract section 12). A frame of another plan id drops the partial plan and starts the new
// one; a frame that contradicts one already held for the same step, a step number at or past the
// header's count, or a misplaced end marker drops the plan (Inconsistent). Fixed size, no heap, O(1)
// per frame but for the completeness check, O(kMaxPlanSteps).
#pragma once
#include <cstdint>

#include "cmpc_hal/can_protocol.hpp"

namespace cmpc::proto {

struct AssembledStep {
  bool left = false;  // the swing foot
  double x_m = 0.0, y_m = 0.0, yaw_rad = 0.0;
  double single_stance_s = 0.0, double_stance_s = 0.0;
};

struct AssembledPlan {
  std::uint8_t plan_id = 0;
  std::uint16_t first_index = 0;  // mod 65536
  double start_time_s = 0.0;
  std::uint8_t count = 0;
  AssembledStep steps[kMaxPlanSteps]{};
};

enum class AssemblyStatus : std::uint8_t {
  Pending = 0,       // the frame was taken; the plan is not whole yet
  Complete = 1,      // `out` holds the whole plan; the assembler is empty again
  Restarted = 2,     // a new plan id: the partial plan before it was dropped, this frame taken
  Inconsistent = 3,  // the frame contradicts the plan: the plan is dropped, the assembler empty
  NotAPlanFrame = 4, // another message: ignored
};

class PlanAssembler {
 public:
  // Takes one decoded, usable frame (ProtocolReceiver::receive's usable()).
  AssemblyStatus add(const DecodedFrame& f, AssembledPlan& out);
  void reset();
  bool active() const { return active_; }

 private:
  bool take_header(const FootstepPlanHeaderMsg& h);
  bool take_placement(const FootstepPlacementMsg& p);
  bool take_timing(const FootstepTimingMsg& t);
  bool complete() const;

  AssembledPlan plan_{};
  bool active_ = false;
  bool have_header_ = false;
  bool placed_[kMaxPlanSteps] = {};
  bool timed_[kMaxPlanSteps] = {};
  bool end_[kMaxPlanSteps] = {};
};

}  // namespace cmpc::proto
