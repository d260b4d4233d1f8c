// Offline replay: a candump log fed through the firmware loop on a FakeClock, tick by tick, as the
// loop would have received it; the setpoints it sends are collected. When the log holds the
// controller's own setpoints too, they are compared with the replayed ones in order.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "cmpc_hal/can_frame.hpp"
#include "cmpc_sil/host_config.hpp"
#include "cmpc_sim/closed_loop.hpp"

namespace cmpc::sil {

struct ReplaySetpoint {
  std::int64_t k = 0;
  double t = 0.0;  // s from the log's first frame
  double x = 0.0, y = 0.0;
  std::uint16_t flags = 0;
};

struct ReplayResult {
  std::vector<ReplaySetpoint> replayed;
  std::vector<ReplaySetpoint> logged;  // the log's own ZmpSetpoint frames, in order
  std::size_t compared = 0;
  double max_difference = 0.0;  // m, over both axes of the compared setpoints
  std::int64_t ticks = 0;
};

// Throws std::runtime_error on an unsupported horizon or a configuration the loop refuses.
ReplayResult replay_log(const HostConfig& c, sim::ControllerId id, const std::vector<hal::TimestampedFrame>& log);

// Writes setpoints.csv (k,t,x,y,flags) into out_dir, complete or absent.
void write_setpoints_csv(const std::string& path, const std::vector<ReplaySetpoint>& s);

}  // namespace cmpc::sil
