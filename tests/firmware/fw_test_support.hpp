// Helpers of the firmware suites: the paper's config with overrides, run through cmpc-sil's
// lock-step harness (tools/sil), and one-line summaries of a run's counters.
#pragma once
#include <string>
#include <vector>

#include "cmpc_sil/sil_run.hpp"

namespace cmpc_fw_test {

inline cmpc::sil::HostConfig paper(std::vector<std::string> sets) {
  return cmpc::sil::load_host_config(CMPC_PAPER_CONFIG, sets);
}

inline cmpc::sil::SilOptions quiet() {
  cmpc::sil::SilOptions o;
  o.timing = false;
  return o;
}

inline bool any_tick(const cmpc::sil::SilResult& r, std::uint16_t flag) { return (r.flags_seen & flag) != 0; }

}  // namespace cmpc_fw_test
