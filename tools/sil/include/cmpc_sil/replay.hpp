// Offline replay: a candump log fed through the firmware loop on a FakeClock, tick by tick, as the
// loop would have received it; the setpoints it sends are collected. When the log holds the
// controller's own setpoints too, each is compared with the replayed setpoint it must be.
#pragma once
#include <cstdint>
#include <istream>
#include <stdexcept>
#include <string>
#include <vector>

#include "cmpc_hal/can_frame.hpp"
#include "cmpc_hal/can_protocol.hpp"
#include "cmpc_sil/host_config.hpp"
#include "cmpc_sim/closed_loop.hpp"

namespace cmpc::sil {

struct ReplaySetpoint {
  std::int64_t k = 0;  // the tick: periods since the log's first frame (lock-step: bursts before it)
  double t = 0.0;  // s from the log's first frame
  double x = 0.0, y = 0.0;
  std::uint16_t flags = 0;
  std::uint8_t counter = 0;  // the frame's E2E alive counter
};

struct ReplayResult {
  std::vector<ReplaySetpoint> replayed;
  std::vector<ReplaySetpoint> logged;  // the log's own ZmpSetpoint frames with a good CRC, in order
  // The log's data frames at the firmware's ZmpSetpoint identifier that do not decode (DLC, E2E
  // CRC, reserved bits, range): not in `logged`, so never compared; cmpc-replay calls it a bad log.
  std::size_t undecodable = 0;
  std::size_t first_undecodable_frame = 0;  // 1-based index in the log's frames (0: none)
  proto::DecodeStatus first_undecodable_status = proto::DecodeStatus::Ok;
  // Each logged setpoint is matched to the replayed one with its alive counter sent at its tick or
  // up to 3 ticks before (a frame delayed, held back or duplicated on the bus keeps its counter).
  std::size_t compared = 0;
  std::size_t unmatched = 0;    // logged setpoints with no replayed counterpart
  double max_difference = 0.0;  // m, over both axes of the compared setpoints
  std::int64_t ticks = 0;
};

// The work a log may ask for, bounded before the replay starts (a log is input, not a budget):
// frames kept in memory, a silent gap between two frames (the replay steps every period across
// it), and the periods of the whole replay.
inline constexpr std::size_t kMaxLogFrames = 5000000;
inline constexpr std::int64_t kMaxLogGapNs = 60LL * 1000000000LL;  // 60 s
inline constexpr std::int64_t kMaxReplayTicks = 1000000;

// A log that cannot be replayed as it is (cmpc-replay exits 2): what() names the file or line.
struct BadLog : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Thrown when ReplayOptions::stop said so (SIGINT): nothing was written.
struct ReplayInterrupted : std::runtime_error {
  ReplayInterrupted() : std::runtime_error("interrupted") {}
};

// Reads a candump log (tools/can's reader) as the frames a replay feeds; error and CAN FD frames
// are skipped. Throws BadLog naming the file (and the bad line's number) when it cannot be read,
// has a malformed or too-long line (reading stops there: a file without newlines is not read to
// its end), holds no frame or more than kMaxLogFrames, or a timestamp earlier than the one
// before it.
std::vector<hal::TimestampedFrame> read_bus_log(const std::string& path);
// The same from a stream; `path` names it in the errors.
std::vector<hal::TimestampedFrame> read_bus_log(std::istream& in, const std::string& path);

// Throws std::runtime_error on an unsupported horizon or a configuration the loop refuses.
// By default tick k is released at the log's first frame + k periods (a log whose times are the
// loop's schedule: cmpc-sil's). lockstep: a log of cmpc-fw-lockstep, whose ticks were released
// by the plant's bursts: one first (waiting) tick, then one tick after each RobotStateY frame of
// the log with the frames up to it, stamped with the tick's nominal time, and a last tick with
// the rest; k is then the number of RobotStateY frames before the setpoint, on both sides.
// Throws BadLog when no frame of the log belongs to the protocol at the firmware's base id, or
// (clocked replay) a gap between frames exceeds kMaxLogGapNs or the log spans more than
// kMaxReplayTicks periods, or (lock-step) it holds kMaxReplayTicks triggers or more. `stop` is asked every period; true ends the replay (ReplayInterrupted).
ReplayResult replay_log(const HostConfig& c, sim::ControllerKind id, const std::vector<hal::TimestampedFrame>& log,
                        bool lockstep = false, bool (*stop)() = nullptr);

// Writes setpoints.csv (k,t,x,y,flags) into out_dir, complete or absent.
void write_setpoints_csv(const std::string& path, const std::vector<ReplaySetpoint>& s);

}  // namespace cmpc::sil
