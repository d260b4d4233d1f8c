// candump -l logs: a written log reads back frame for frame (ids of both widths, every DLC,
// remote frames, stamps); a hand-written log with odd spacing, tabs, CRLF, extended and remote
// frames, an error frame, an FD frame, malformed and over-long lines gives exactly its frames and
// counts every other line; the writer leaves no file behind unless committed.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <streambuf>
#include <string>

#include "cmpc_can/candump.hpp"

#include <CppUTest/TestHarness.h>

using namespace cmpc::can;
using cmpc::hal::CanFrame;

namespace {

bool same(const CanFrame& a, const CanFrame& b) {
  if (a.id != b.id || a.dlc != b.dlc || a.flags != b.flags) return false;
  if (a.remote()) return true;
  for (int i = 0; i < a.dlc; ++i) {
    if (a.data[i] != b.data[i]) return false;
  }
  return true;
}

bool exists(const std::string& path) { return std::ifstream(path).good(); }

}  // namespace

TEST_GROUP(CandumpLogs){};

TEST(CandumpLogs, WrittenLogReadsBackFrameForFrame) {
  const std::string path = "candump_round_trip.log";
  std::remove(path.c_str());
  CandumpRecord sent[64];
  std::uint32_t state = 12345;
  auto next = [&state] { return state = state * 1103515245u + 12345u; };
  for (int i = 0; i < 64; ++i) {
    CandumpRecord& r = sent[i];
    r.time_ns = 1700000000LL * 1000000000LL + static_cast<std::int64_t>(i) * 1234000;  // whole microseconds
    std::snprintf(r.iface, sizeof r.iface, "%s", i % 3 == 0 ? "vcan0" : "can1");
    r.frame.flags = static_cast<std::uint8_t>(i % 4 == 1 ? CanFrame::kExtended : 0);
    if (i % 9 == 4) r.frame.flags = static_cast<std::uint8_t>(r.frame.flags | CanFrame::kRemote);
    r.frame.id = next() & (r.frame.extended() ? CanFrame::kExtendedIdMask : CanFrame::kStandardIdMask);
    r.frame.dlc = static_cast<std::uint8_t>(i % 9);
    for (int k = 0; k < 8; ++k) r.frame.data[k] = k < r.frame.dlc && !r.frame.remote() ? static_cast<std::uint8_t>(next() >> 16) : 0;
  }
  {
    CandumpFileWriter w(path);
    CHECK(w.ok());
    for (const CandumpRecord& r : sent) w.write(r);
    CHECK(w.commit());
  }
  std::ifstream in(path);
  CandumpReader reader(in);
  CandumpRecord got;
  int n = 0;
  while (reader.next(got)) {
    CHECK(n < 64);
    CHECK(same(sent[n].frame, got.frame));
    CHECK_EQUAL(sent[n].time_ns, got.time_ns);
    STRCMP_EQUAL(sent[n].iface, got.iface);
    ++n;
  }
  CHECK_EQUAL(64, n);
  CHECK_EQUAL(0u, reader.bad_lines());
  std::remove(path.c_str());
}

TEST(CandumpLogs, FormatIsCandumps) {
  CandumpRecord r;
  r.time_ns = 12345678901234;
  r.frame.id = 0x1A;
  r.frame.dlc = 3;
  r.frame.data[0] = 0xDE;
  r.frame.data[1] = 0xAD;
  r.frame.data[2] = 0x01;
  STRCMP_EQUAL("(0000012345.678901) can0 01A#DEAD01", format_candump_line(r).c_str());
  r.frame.flags = CanFrame::kExtended | CanFrame::kRemote;
  r.frame.id = 0x1ABCDEF;
  STRCMP_EQUAL("(0000012345.678901) can0 01ABCDEF#R3", format_candump_line(r).c_str());
}

TEST(CandumpLogs, HandWrittenLogWithOddLines) {
  std::ifstream in(CMPC_TEST_DATA_DIR "/odd_spacing.log");
  CHECK(in.good());
  CandumpReader reader(in);
  CandumpRecord r;
  struct Expected {
    std::uint32_t id;
    std::uint8_t dlc;
    std::uint8_t flags;
    std::int64_t time_us;
  };
  const Expected expected[] = {
      {0x100, 8, 0, 1},
      {0x7FF, 0, 0, 2},
      {0x12345678, 4, CanFrame::kExtended, 3},
      {0x123, 0, CanFrame::kRemote, 4},
      {0x1FFFFFFF, 8, CanFrame::kExtended | CanFrame::kRemote, 5},
      {0x321, 2, 0, 7},
      {0x0A1, 2, 0, 13},
      {0x0A1, 2, 0, 13},
  };  // line 18 (0x456, no newline) comes after the too-long line 17, which ends the reading
  std::size_t n = 0;
  while (reader.next(r)) {
    CHECK(n < sizeof expected / sizeof expected[0]);
    CHECK_EQUAL(expected[n].id, r.frame.id);
    CHECK_EQUAL(expected[n].dlc, r.frame.dlc);
    CHECK_EQUAL(expected[n].flags, r.frame.flags);
    CHECK_EQUAL(1700000000LL * 1000000000LL + expected[n].time_us * 1000, r.time_ns);
    ++n;
  }
  CHECK_EQUAL(sizeof expected / sizeof expected[0], n);
  const CandumpCounts& c = reader.counts();
  CHECK_TRUE(reader.stopped());
  CHECK_EQUAL(17u, c.lines);
  CHECK_EQUAL(8u, c.frames);
  CHECK_EQUAL(2u, c.remote);
  CHECK_EQUAL(1u, c.blank);
  CHECK_EQUAL(1u, c.error_frames);
  CHECK_EQUAL(1u, c.fd_frames);
  CHECK_EQUAL(5u, c.malformed);
  CHECK_EQUAL(1u, c.too_long);
  CHECK_EQUAL(10u, c.first_bad_line);
}

TEST(CandumpLogs, ParserRejectsWithoutWritingTheRecord) {
  const char* bad[] = {
      "(1.5 can0 123#00", "(.5) can0 123#00", "(1.) can0 123#00", "(1.0)can0 123#00", "(1.0) can0",
      "(1.0) can0 123", "(1.0) can0 #00", "(1.0) can0 12G#00", "(1.0) can0 123#0G", "(1.0) can0 123#R9",
      "(1.0) can0 123#00 X", "(1.0) can0 123#00 T T", "(12345678901.0) can0 123#00", "(9000000001.0) can0 123#00", "(1.0123456789) can0 123#00",
      "(1.0) averyveryverylongifname 123#00", "(1.0) can0 5FFFFFFF#00",
  };
  for (const char* line : bad) {
    CandumpRecord r;
    r.frame.id = 0x55;
    const LineStatus st = parse_candump_line(line, std::char_traits<char>::length(line), r);
    CHECK_TEXT(st == LineStatus::Malformed, line);
    CHECK_EQUAL(0x55u, r.frame.id);
  }
  CandumpRecord r;
  const std::string long_line(kMaxLineLength + 1, ' ');
  CHECK(parse_candump_line(long_line.data(), long_line.size(), r) == LineStatus::TooLong);
}

namespace {
// An endless stream of one byte (as /dev/zero) that counts what was read from it.
class EndlessBuf : public std::streambuf {
 public:
  explicit EndlessBuf(char c) { std::fill(buf_, buf_ + sizeof buf_, c); }
  std::size_t read = 0;

 protected:
  int_type underflow() override {
    read += sizeof buf_;
    setg(buf_, buf_, buf_ + sizeof buf_);
    return traits_type::to_int_type(buf_[0]);
  }

 private:
  char buf_[64];
};
}  // namespace

TEST(CandumpLogs, ReaderBoundsWhatItReadsOfALineWithoutNewline) {
  for (char c : {'\0', 'A', ' '}) {
    EndlessBuf buf(c);
    std::istream in(&buf);
    CandumpReader reader(in);
    CandumpRecord r;
    CHECK_FALSE(reader.next(r));
    CHECK_TRUE(reader.stopped());
    CHECK_EQUAL(1u, reader.counts().too_long);
    CHECK_EQUAL(1u, reader.counts().first_bad_line);
    CHECK_TEXT(buf.read <= kMaxLineLength + 1 + 64, "read past the line cap");
    CHECK_FALSE(reader.next(r));  // stays stopped, reads nothing more
    CHECK_TEXT(buf.read <= kMaxLineLength + 1 + 64, "read after stopping");
  }
  // A line of exactly the cap is still a line.
  std::istringstream ok("(1.000000) can0 123#" + std::string(kMaxLineLength - 20, ' ') + "\n(2.000000) can0 124#\n");
  CandumpReader reader(ok);
  CandumpRecord r;
  CHECK_TRUE(reader.next(r));
  CHECK_TRUE(reader.next(r));
  CHECK_FALSE(reader.stopped());
}

TEST(CandumpLogs, UncommittedWriterLeavesNothing) {
  const std::string path = "candump_uncommitted.log";
  std::remove(path.c_str());
  {
    CandumpFileWriter w(path);
    CandumpRecord r;
    w.write(r);
  }
  CHECK_FALSE(exists(path));
  CHECK_FALSE(exists(path + ".tmp"));
  CandumpFileWriter nowhere("/nonexistent-dir/x.log");
  CHECK_FALSE(nowhere.ok());
  CHECK_FALSE(nowhere.commit());
}
