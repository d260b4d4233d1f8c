// can-utils' `candump -l` log format, read and written: one frame per line,
//   (SECONDS.MICROS) IFACE ID#DATA [T|R]
// ID is 3 hex digits (standard) or 8 (extended; 8 digits with bit 29 set is an error frame),
// DATA 0..8 bytes as hex pairs, `ID#R` / `ID#Rn` a remote frame of DLC n. CAN FD (`ID##...`)
// lines are recognised and skipped. So any bus recording can be fed to the project and any of its
// runs inspected with candump/canplayer/python-can.
//
// The line parser never throws and never allocates (the fuzz harness drives it); the stream
// reader caps line length (kMaxLineLength) and counts every line it does not return as a frame.
#pragma once
#include <cstddef>
#include <cstdint>
#include <istream>
#include <memory>
#include <string>

#include "cmpc_hal/can_frame.hpp"

namespace cmpc::tools {
class AtomicFile;
}

namespace cmpc::can {

constexpr std::size_t kMaxLineLength = 256;  // a classic-frame line is < 60 characters
constexpr std::size_t kMaxIfaceLength = 15;  // IFNAMSIZ - 1

struct CandumpRecord {
  std::int64_t time_ns = 0;  // the log's stamp (written with microsecond resolution)
  char iface[kMaxIfaceLength + 1] = {'c', 'a', 'n', '0', 0};
  hal::CanFrame frame{};
};

enum class LineStatus : std::uint8_t {
  Frame = 0,       // a data or remote frame
  Blank = 1,       // empty or whitespace only
  ErrorFrame = 2,  // an error frame: skipped
  FdFrame = 3,     // CAN FD: skipped (the protocol is classic CAN)
  Malformed = 4,   // anything else
  TooLong = 5,     // longer than kMaxLineLength
};

// Parses one line (without its newline; a trailing '\r' is allowed). `out` is written only for
// LineStatus::Frame.
LineStatus parse_candump_line(const char* line, std::size_t length, CandumpRecord& out);

// The line for one record, without newline: `(0000000012.345678) can0 123#1122334455667788`.
std::string format_candump_line(const CandumpRecord& r);

struct CandumpCounts {
  std::uint64_t lines = 0;
  std::uint64_t frames = 0;       // returned by next()
  std::uint64_t remote = 0;       // of which remote frames
  std::uint64_t blank = 0;
  std::uint64_t error_frames = 0;  // skipped
  std::uint64_t fd_frames = 0;     // skipped
  std::uint64_t malformed = 0;     // skipped
  std::uint64_t too_long = 0;      // skipped
  std::uint64_t first_bad_line = 0;  // 1-based number of the first malformed or too-long line, 0: none
};

// Reads frames from a stream, skipping (and counting) every line that is not one. A line longer
// than kMaxLineLength ends the reading: at most kMaxLineLength + 1 bytes of it are read (input
// with no newline, /dev/zero, is never read to its end), it is counted as too long and next()
// returns false from then on (stopped() tells).
class CandumpReader {
 public:
  explicit CandumpReader(std::istream& in) : in_(in) {}
  // True with the next frame; false at the end of the stream.
  bool next(CandumpRecord& out);
  const CandumpCounts& counts() const { return counts_; }
  // Malformed or too-long lines seen (error and FD frames are not errors).
  std::uint64_t bad_lines() const { return counts_.malformed + counts_.too_long; }
  // True after a too-long line stopped the reading (the rest of the stream was not read).
  bool stopped() const { return stopped_; }

 private:
  std::istream& in_;
  CandumpCounts counts_{};
  bool stopped_ = false;
  char line_[kMaxLineLength + 1] = {};
};

// Writes a log completely or not at all (cmpc_tools/atomic_output.hpp): lines go to a temporary
// beside PATH, commit() flushes, closes, checks and renames it to PATH; a FIFO or device at PATH is
// written as a stream, never replaced. Destroyed without commit() (or on SIGINT, see
// cmpc_tools/interrupt.hpp), the temporary is removed. ok() is false when PATH cannot be opened
// (a directory, a missing parent, no permission): error() says why.
class CandumpFileWriter {
 public:
  explicit CandumpFileWriter(std::string path);
  ~CandumpFileWriter();
  CandumpFileWriter(const CandumpFileWriter&) = delete;
  CandumpFileWriter& operator=(const CandumpFileWriter&) = delete;

  bool ok() const;
  void write(const CandumpRecord& r);
  // False when anything failed: then PATH is untouched (error() says why).
  [[nodiscard]] bool commit();
  const std::string& path() const { return path_; }
  const std::string& error() const { return error_; }

 private:
  std::string path_;
  std::unique_ptr<tools::AtomicFile> file_;
  std::string error_;
  bool failed_ = false;
  bool committed_ = false;
};

}  // namespace cmpc::can
