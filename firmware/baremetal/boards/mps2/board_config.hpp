// This board's firmware configuration: the paper's NAO-sized robot on a calm deck, the same robot
// as config/robot-nao.toml (which explains every value; tests/firmware's robot-config suite checks
// that the two agree). A board has no file system: the configuration is compiled in and checked by
// the compiler (the static_assert below names nothing, so check_robot_config() in a constexpr
// context is the tool: a bad field fails the build).
#pragma once
#include "cmpc_fw/robot_config.hpp"

namespace cmpc::board {

constexpr fw::RobotConfig make_board_config() {
  fw::RobotConfig c{};  // robot, horizon, gait, solver, bus: the defaults (the paper's NAO, 100 Hz)
  c.bounds[0] = {-0.1, 0.1, -1.0, 1.0};  // x: a_min, a_max (m/s^2), j_min, j_max (m/s^3)
  c.bounds[1] = {-0.3, 0.3, -2.0, 2.0};  // y
  c.accelerometers.max_age_ns = 15 * fw::kNsPerMs;
  c.safety.state_max_age_ns = 15 * fw::kNsPerMs;
  // The start policy, given explicitly (as config/robot-nao.toml): tick 0 carries these bounds
  // with the paper's T_init, so none starts as wait would; the certificate code is linked either way.
  c.start.policy = fw::StartPolicy::None;
  c.start.max_wait = 1.0;  // s
  return c;
}

inline constexpr fw::RobotConfig kBoardConfig = make_board_config();
static_assert(fw::check_robot_config(kBoardConfig).ok(), "the board's configuration has a bad field");

}  // namespace cmpc::board
