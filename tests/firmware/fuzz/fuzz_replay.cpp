// libFuzzer harness: cmpc-replay's whole path on arbitrary bytes, the log text through the
// candump reader (read_bus_log), the protocol's receiver and the firmware loop (replay_log), clocked
// and lock-step. Oracles: no crash, no sanitizer report, every input ends within libFuzzer's
// -timeout and -rss_limit_mb (the replay's work is bounded up front: a gap or span beyond its
// bounds is a BadLog, not a long loop); a bad log is BadLog (cmpc-replay's exit 2); a replayed log
// accounts for every logged setpoint (compared + unmatched = logged).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>

#include "cmpc_sil/host_config.hpp"
#include "cmpc_sil/replay.hpp"

namespace {
const cmpc::sil::HostConfig& config() {
  static const cmpc::sil::HostConfig c = cmpc::sil::load_host_config("", {"controller.kind=c1", "scenario.kind=sine"});
  return c;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const bool lockstep = (data[0] & 1) != 0;  // the first byte picks the mode, the rest is the log
  std::istringstream in(std::string(reinterpret_cast<const char*>(data) + 1, size - 1));
  const cmpc::sil::HostConfig& c = config();
  try {
    const auto log = cmpc::sil::read_bus_log(in, "fuzz.log");
    const cmpc::sil::ReplayResult r =
        cmpc::sil::replay_log(c, cmpc::sil::firmware_controller(c.sim), log, lockstep);
    if (r.compared + r.unmatched != r.logged.size()) std::abort();
    if (!(r.max_difference >= 0.0)) std::abort();
  } catch (const cmpc::sil::BadLog&) {
    // exit 2: named in the message
  }
  return 0;
}
