// candump -l lines: a hand-written scanner over (pointer, length), no exceptions, no heap.
#include "cmpc_can/candump.hpp"

#include <cstdio>
#include <stdexcept>
#include <utility>

#include "cmpc_tools/atomic_output.hpp"

namespace cmpc::can {
namespace {

bool is_space(char c) { return c == ' ' || c == '\t'; }

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

struct Cursor {
  const char* p;
  const char* end;
  bool done() const { return p == end; }
  void skip_space() {
    while (p != end && is_space(*p)) ++p;
  }
};

// (SECONDS.FRACTION): up to 10 digits of seconds (candump writes %010lu), 1..9 of fraction, and a
// time that fits int64 nanoseconds.
constexpr std::int64_t kMaxSeconds = 9000000000;
bool parse_time(Cursor& c, std::int64_t& time_ns) {
  if (c.done() || *c.p != '(') return false;
  ++c.p;
  std::int64_t seconds = 0;
  int digits = 0;
  while (!c.done() && *c.p >= '0' && *c.p <= '9') {
    if (++digits > 10) return false;
    seconds = seconds * 10 + (*c.p - '0');
    ++c.p;
  }
  if (digits == 0 || seconds > kMaxSeconds || c.done() || *c.p != '.') return false;
  ++c.p;
  std::int64_t frac = 0;
  int frac_digits = 0;
  while (!c.done() && *c.p >= '0' && *c.p <= '9') {
    if (++frac_digits > 9) return false;
    frac = frac * 10 + (*c.p - '0');
    ++c.p;
  }
  if (frac_digits == 0 || c.done() || *c.p != ')') return false;
  ++c.p;
  for (int i = frac_digits; i < 9; ++i) frac *= 10;
  time_ns = seconds * 1000000000 + frac;
  return true;
}

}  // namespace

LineStatus parse_candump_line(const char* line, std::size_t length, CandumpRecord& out) {
  if (length > kMaxLineLength) return LineStatus::TooLong;
  Cursor c{line, line + length};
  while (c.end != c.p && (c.end[-1] == '\r' || c.end[-1] == '\n' || is_space(c.end[-1]))) --c.end;
  c.skip_space();
  if (c.done()) return LineStatus::Blank;

  CandumpRecord r;
  if (!parse_time(c, r.time_ns)) return LineStatus::Malformed;
  if (c.done() || !is_space(*c.p)) return LineStatus::Malformed;
  c.skip_space();

  std::size_t n = 0;
  while (!c.done() && !is_space(*c.p)) {
    const char ch = *c.p;
    if (n == kMaxIfaceLength || ch == '#' || ch == '(' || ch == ')' || static_cast<unsigned char>(ch) < 0x21 ||
        static_cast<unsigned char>(ch) > 0x7E) {
      return LineStatus::Malformed;
    }
    r.iface[n++] = ch;
    ++c.p;
  }
  r.iface[n] = '\0';
  if (n == 0 || c.done()) return LineStatus::Malformed;
  c.skip_space();

  // ID: 3 hex digits standard, 8 extended.
  std::uint32_t id = 0;
  int id_digits = 0;
  while (!c.done() && *c.p != '#') {
    const int v = hex_value(*c.p);
    if (v < 0 || ++id_digits > 8) return LineStatus::Malformed;
    id = (id << 4) | static_cast<std::uint32_t>(v);
    ++c.p;
  }
  if (c.done() || (id_digits != 3 && id_digits != 8)) return LineStatus::Malformed;
  ++c.p;  // '#'
  if (id_digits == 8) {
    if ((id & 0x20000000u) != 0) return LineStatus::ErrorFrame;  // CAN_ERR_FLAG
    if ((id & ~hal::CanFrame::kExtendedIdMask) != 0) return LineStatus::Malformed;
    r.frame.flags = hal::CanFrame::kExtended;
  } else if (id > hal::CanFrame::kStandardIdMask) {
    return LineStatus::Malformed;
  }
  r.frame.id = id;
  if (!c.done() && *c.p == '#') return LineStatus::FdFrame;

  if (!c.done() && (*c.p == 'R' || *c.p == 'r')) {
    ++c.p;
    r.frame.flags = static_cast<std::uint8_t>(r.frame.flags | hal::CanFrame::kRemote);
    r.frame.dlc = 0;
    if (!c.done() && !is_space(*c.p)) {
      const int v = hex_value(*c.p);
      if (v < 0 || v > 8) return LineStatus::Malformed;
      r.frame.dlc = static_cast<std::uint8_t>(v);
      ++c.p;
    }
  } else {
    std::uint8_t dlc = 0;
    while (!c.done() && !is_space(*c.p)) {
      if (c.end - c.p < 2 || dlc == hal::CanFrame::kMaxDlc) return LineStatus::Malformed;
      const int hi = hex_value(c.p[0]);
      const int lo = hex_value(c.p[1]);
      if (hi < 0 || lo < 0) return LineStatus::Malformed;
      r.frame.data[dlc++] = static_cast<std::uint8_t>((hi << 4) | lo);
      c.p += 2;
    }
    r.frame.dlc = dlc;
  }
  // Optional direction flag of `candump -x`: T (sent) or R (received).
  c.skip_space();
  if (!c.done()) {
    if ((*c.p != 'T' && *c.p != 'R') || c.end - c.p != 1) return LineStatus::Malformed;
    ++c.p;
  }
  out = r;
  return LineStatus::Frame;
}

std::string format_candump_line(const CandumpRecord& r) {
  char buf[96];
  const std::int64_t t = r.time_ns < 0 ? 0 : r.time_ns;
  int n = std::snprintf(buf, sizeof buf, "(%010lld.%06lld) %s ", static_cast<long long>(t / 1000000000),
                        static_cast<long long>((t % 1000000000) / 1000), r.iface[0] != '\0' ? r.iface : "can0");
  std::string line(buf, static_cast<std::size_t>(n > 0 ? n : 0));
  const hal::CanFrame& f = r.frame;
  n = f.extended() ? std::snprintf(buf, sizeof buf, "%08X#", static_cast<unsigned>(f.id & hal::CanFrame::kExtendedIdMask))
                   : std::snprintf(buf, sizeof buf, "%03X#", static_cast<unsigned>(f.id & hal::CanFrame::kStandardIdMask));
  line.append(buf, static_cast<std::size_t>(n));
  const std::uint8_t dlc = f.dlc > hal::CanFrame::kMaxDlc ? hal::CanFrame::kMaxDlc : f.dlc;
  if (f.remote()) {
    line += 'R';
    if (dlc > 0) line += static_cast<char>('0' + dlc);
    return line;
  }
  for (std::uint8_t i = 0; i < dlc; ++i) {
    std::snprintf(buf, sizeof buf, "%02X", f.data[i]);
    line.append(buf, 2);
  }
  return line;
}

bool CandumpReader::next(CandumpRecord& out) {
  for (;;) {
    if (stopped_) return false;
    // Read one line into the fixed buffer; one byte past the cap makes it too long and ends the
    // reading there (what is read is bounded, not only what is kept).
    std::size_t n = 0;
    bool too_long = false;
    bool any = false;
    int ch = 0;
    while ((ch = in_.get()) != std::char_traits<char>::eof()) {
      any = true;
      if (ch == '\n') break;
      if (n == kMaxLineLength) {
        too_long = true;
        stopped_ = true;
        break;
      }
      line_[n++] = static_cast<char>(ch);
    }
    if (!any) return false;
    ++counts_.lines;
    const LineStatus st = too_long ? LineStatus::TooLong : parse_candump_line(line_, n, out);
    switch (st) {
      case LineStatus::Frame:
        ++counts_.frames;
        if (out.frame.remote()) ++counts_.remote;
        return true;
      case LineStatus::Blank: ++counts_.blank; break;
      case LineStatus::ErrorFrame: ++counts_.error_frames; break;
      case LineStatus::FdFrame: ++counts_.fd_frames; break;
      case LineStatus::Malformed:
      case LineStatus::TooLong:
        if (st == LineStatus::Malformed) {
          ++counts_.malformed;
        } else {
          ++counts_.too_long;
        }
        if (counts_.first_bad_line == 0) counts_.first_bad_line = counts_.lines;
        break;
    }
  }
}

CandumpFileWriter::CandumpFileWriter(std::string path) : path_(std::move(path)) {
  try {
    file_ = std::make_unique<tools::AtomicFile>(path_);
  } catch (const std::exception& e) {
    error_ = e.what();
    failed_ = true;
  }
}

CandumpFileWriter::~CandumpFileWriter() = default;  // AtomicFile discards an uncommitted temporary

bool CandumpFileWriter::ok() const { return file_ && !failed_ && static_cast<bool>(file_->stream()); }

void CandumpFileWriter::write(const CandumpRecord& r) {
  if (!ok()) return;
  const std::string line = format_candump_line(r);
  file_->write(line);
  file_->write("\n");
  if (!file_->stream()) failed_ = true;
}

bool CandumpFileWriter::commit() {
  if (committed_) return false;
  committed_ = true;
  if (!file_) return false;
  if (failed_) {
    if (error_.empty()) error_ = "error writing " + path_;
    file_.reset();  // discards the temporary
    return false;
  }
  try {
    file_->commit();
  } catch (const std::exception& e) {
    error_ = e.what();
    failed_ = true;
    return false;
  }
  return true;
}

}  // namespace cmpc::can
