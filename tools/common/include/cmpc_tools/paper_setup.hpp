// The paper's study setup as code: the defaults of the simulator's SimConfig and the parameters
// of the bare-metal test images (tests/cross/baremetal) both come from here, so the images are the
// host's runs without a re-typed constant; config/paper.toml writes the same values as a file.
// The model (g, l) and the gait are core's defaults (LipParams, GaitParams); the scenarios' are
// in surface_profile.hpp.
#pragma once

namespace cmpc::tools::paper {

inline constexpr int kN = 100;                  // slices
inline constexpr double kHorizonTime = 1.0;     // T_c, s: dt = 0.01 s
inline constexpr double kRhoScale = 1e6;        // the fallback's slack weight (controller.rho_scale)
inline constexpr double kFeasibilityTol = 1e-11;  // m (solver.feasibility_tol)
inline constexpr int kSubsteps = 10;            // RK4 sub-steps per tick (contract section 7)
inline constexpr double kJerkBound[2] = {1.0, 2.0};  // x, y: j_max = -j_min, m/s^3

}  // namespace cmpc::tools::paper
