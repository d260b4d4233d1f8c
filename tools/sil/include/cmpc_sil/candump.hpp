// candump log files (`candump -L` format): "(seconds.micros) iface ID#HEXDATA", one frame a line.
#pragma once
#include <cstdio>
#include <string>
#include <vector>

#include "cmpc_hal/can_frame.hpp"

namespace cmpc::sil {

// Writes to `path`.tmp and renames on close(), so the log is complete or absent.
class CandumpWriter {
 public:
  CandumpWriter(const std::string& path, std::string iface);  // throws std::runtime_error
  ~CandumpWriter();
  void write(const hal::TimestampedFrame& f);
  void close();  // throws on a write error
  CandumpWriter(const CandumpWriter&) = delete;
  CandumpWriter& operator=(const CandumpWriter&) = delete;

 private:
  std::string path_, tmp_, iface_;
  std::FILE* f_ = nullptr;
};

std::string format_candump_line(const hal::TimestampedFrame& f, const std::string& iface);
// Parses one line; false on a malformed one. Times are kept to the microsecond the format has.
bool parse_candump_line(const std::string& line, hal::TimestampedFrame& out);
// Reads a whole log; throws std::runtime_error naming the file and line of the first bad line,
// and for an empty log.
std::vector<hal::TimestampedFrame> read_candump(const std::string& path);

}  // namespace cmpc::sil
