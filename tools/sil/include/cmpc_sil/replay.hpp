// Offline replay: a candump log fed through the firmware loop on a FakeClock, tick by tick, as the
// loop would have received it; the setpoints it sends are collected. When the log holds the
// controller's own setpoints too, each is compared with the replayed setpoint it must be.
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
  std::uint8_t counter = 0;  // the frame's E2E alive counter
};

struct ReplayResult {
  std::vector<ReplaySetpoint> replayed;
  std::vector<ReplaySetpoint> logged;  // the log's own ZmpSetpoint frames with a good CRC, in order
  // Each logged setpoint is matched to the replayed one with its alive counter sent at its tick or
  // up to 3 ticks before (a frame delayed, held back or duplicated on the bus keeps its counter).
  std::size_t compared = 0;
  std::size_t unmatched = 0;    // logged setpoints with no replayed counterpart
  double max_difference = 0.0;  // m, over both axes of the compared setpoints
  std::int64_t ticks = 0;
};

// Reads a candump log (tools/can's reader) as the frames a replay feeds; error and CAN FD frames
// are skipped. Throws std::runtime_error naming the file (and the first bad line's number) when
// it cannot be read, has a malformed or too-long line, or holds no frame.
std::vector<hal::TimestampedFrame> read_bus_log(const std::string& path);

// Throws std::runtime_error on an unsupported horizon or a configuration the loop refuses.
ReplayResult replay_log(const HostConfig& c, sim::ControllerId id, const std::vector<hal::TimestampedFrame>& log);

// Writes setpoints.csv (k,t,x,y,flags) into out_dir, complete or absent.
void write_setpoints_csv(const std::string& path, const std::vector<ReplaySetpoint>& s);

}  // namespace cmpc::sil
