// The firmware configuration file on Linux: a TOML file of the RobotConfig fields
// (firmware/include/cmpc_fw/robot_config.hpp; commented example config/robot-nao.toml), read by
// cmpc-fw --config FILE [--set key=value]. Every key is type- and range-checked before it is
// converted; an unknown key, a value of the wrong type, one out of range or a bound left out is
// refused with one line naming the file and the key. to_toml() writes every field back with its
// unit (cmpc-fw --print-config): what it writes reads back to the same configuration.
// Host code with a status interface: nothing here throws out of these functions.
#pragma once
#include <string>
#include <vector>

#include "cmpc_fw/robot_config.hpp"

namespace cmpc::fw::host {

struct ConfigLoad {
  bool ok = false;
  std::string error;  // "FILE: key: problem" (or "--set key: problem"), one line
};

// Defaults, then `file` (empty: none), then each "key=value" of `sets` (key: section.name, or
// bounds.x.a_min), then check_robot_config().
ConfigLoad load_robot_config(const std::string& file, const std::vector<std::string>& sets, RobotConfig& out);

// Every key, one section per table, values that read back exactly, units and the derived figures
// (period, message identifiers and timeouts) as comments.
std::string to_toml(const RobotConfig& c);

// The keys with their type, unit and default, one per line (cmpc-fw --help-config).
std::string keys_help();

}  // namespace cmpc::fw::host
