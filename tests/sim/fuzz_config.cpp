// libFuzzer target over the simulator's configuration: the input is split at the first NUL into a
// TOML file and a list of --set assignments (one per line). Any input must end in a SimConfig or a
// ConfigError, never a crash, a hang or another exception; an accepted configuration must
// round-trip through to_toml().
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <unistd.h>
#include <vector>

#include "cmpc_sim/sim_config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  const std::size_t nul = input.find('\0');
  const std::string toml = input.substr(0, nul);
  std::vector<std::string> sets;
  if (nul != std::string::npos) {
    std::string rest = input.substr(nul + 1), line;
    for (char ch : rest) {
      if (ch == '\n') {
        sets.push_back(line);
        line.clear();
      } else {
        line += ch;
      }
    }
    if (!line.empty()) sets.push_back(line);
  }
  static const std::string path = "/tmp/cmpc_fuzz_config_" + std::to_string(::getpid()) + ".toml";
  { std::ofstream(path, std::ios::binary) << toml; }
  try {
    const cmpc::sim::SimConfig c = cmpc::sim::load_config(path, sets);
    const std::string again = cmpc::sim::to_toml(c);
    { std::ofstream(path, std::ios::binary) << again; }
    const cmpc::sim::SimConfig back = cmpc::sim::load_config(path, {});
    if (cmpc::sim::to_toml(back) != again) {
      std::fprintf(stderr, "to_toml round trip differs\n");
      std::abort();
    }
  } catch (const cmpc::sim::ConfigError&) {
  }
  return 0;
}
