// libFuzzer harness: the candump line parser and the stream reader on arbitrary bytes. Oracles:
// no crash/UB; a parsed frame is well formed, and formatting it and parsing the line again gives
// the same frame, interface and (microsecond) time; the reader's counts add up to its lines.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <string>

#include "cmpc_can/candump.hpp"

using namespace cmpc::can;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const char* text = reinterpret_cast<const char*>(data);
  CandumpRecord r;
  if (parse_candump_line(text, size, r) == LineStatus::Frame) {
    if (!r.frame.well_formed() || r.frame.error()) std::abort();
    const std::string line = format_candump_line(r);
    CandumpRecord back;
    if (parse_candump_line(line.data(), line.size(), back) != LineStatus::Frame) std::abort();
    const cmpc::hal::CanFrame& a = r.frame;
    const cmpc::hal::CanFrame& b = back.frame;
    if (a.id != b.id || a.dlc != b.dlc || a.flags != b.flags || std::strcmp(r.iface, back.iface) != 0) std::abort();
    if (!a.remote() && std::memcmp(a.data, b.data, a.dlc) != 0) std::abort();
    if (back.time_ns != r.time_ns / 1000 * 1000) std::abort();
  }
  std::istringstream in(std::string(text, size));
  CandumpReader reader(in);
  CandumpRecord rec;
  while (reader.next(rec)) {
    if (!rec.frame.well_formed()) std::abort();
  }
  const CandumpCounts& c = reader.counts();
  if (c.frames + c.blank + c.error_frames + c.fd_frames + c.malformed + c.too_long != c.lines) std::abort();
  return 0;
}
