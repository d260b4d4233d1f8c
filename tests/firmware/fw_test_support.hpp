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

// A scripted event of a cmpc-sil run, at the start of tick k.
inline cmpc::sil::SilEvent event(std::int64_t k, cmpc::sil::SilEvent::Kind kind, std::int64_t param = 0) {
  cmpc::sil::SilEvent e;
  e.k = k;
  e.kind = kind;
  e.param = param;
  return e;
}
inline cmpc::sil::SilEvent supervisor(std::int64_t k, cmpc::proto::SupervisorCommand c) {
  cmpc::sil::SilEvent e = event(k, cmpc::sil::SilEvent::Kind::Supervisor);
  e.command = c;
  return e;
}

// The first tick in `state` at or after `from`, -1 if none.
inline std::int64_t first_in(const cmpc::sil::SilResult& r, cmpc::proto::LoopState state, std::size_t from = 0) {
  for (std::size_t k = from; k < r.reports.size(); ++k)
    if (r.reports[k].state == state) return static_cast<std::int64_t>(k);
  return -1;
}

}  // namespace cmpc_fw_test
