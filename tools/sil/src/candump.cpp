#include "cmpc_sil/candump.hpp"

#include <cinttypes>
#include <cstdlib>
#include <fstream>
#include <stdexcept>

namespace cmpc::sil {

CandumpWriter::CandumpWriter(const std::string& path, std::string iface)
    : path_(path), tmp_(path + ".tmp"), iface_(std::move(iface)) {
  f_ = std::fopen(tmp_.c_str(), "w");
  if (!f_) throw std::runtime_error("cannot write " + tmp_);
}

CandumpWriter::~CandumpWriter() {
  if (f_) {
    std::fclose(f_);
    std::remove(tmp_.c_str());
  }
}

void CandumpWriter::write(const hal::TimestampedFrame& f) { std::fputs(format_candump_line(f, iface_).c_str(), f_); }

void CandumpWriter::close() {
  const bool bad = std::ferror(f_) != 0;
  const bool close_failed = std::fclose(f_) != 0;
  f_ = nullptr;
  if (bad || close_failed || std::rename(tmp_.c_str(), path_.c_str()) != 0) {
    std::remove(tmp_.c_str());
    throw std::runtime_error("error writing " + path_);
  }
}

std::string format_candump_line(const hal::TimestampedFrame& f, const std::string& iface) {
  char buf[96];
  const std::int64_t us = f.rx_time_ns / 1000;
  int n = std::snprintf(buf, sizeof buf, "(%010" PRId64 ".%06" PRId64 ") %s ", us / 1000000, us % 1000000, iface.c_str());
  std::string s(buf, static_cast<std::size_t>(n));
  n = std::snprintf(buf, sizeof buf, f.frame.extended() ? "%08" PRIX32 "#" : "%03" PRIX32 "#", f.frame.id);
  s.append(buf, static_cast<std::size_t>(n));
  if (f.frame.remote()) {
    s += "R";
  } else {
    for (int i = 0; i < f.frame.dlc && i < 8; ++i) {
      std::snprintf(buf, sizeof buf, "%02X", f.frame.data[i]);
      s += buf;
    }
  }
  return s + "\n";
}

namespace {
int hex(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}
}  // namespace

bool parse_candump_line(const std::string& line, hal::TimestampedFrame& out) {
  // (sssss.uuuuuu) iface ID#DATA
  if (line.size() < 4 || line[0] != '(') return false;
  const std::size_t close = line.find(')');
  const std::size_t dot = line.find('.');
  if (close == std::string::npos || dot == std::string::npos || dot > close) return false;
  const std::string sec = line.substr(1, dot - 1), usec = line.substr(dot + 1, close - dot - 1);
  if (sec.empty() || usec.size() != 6) return false;
  for (char c : sec + usec)
    if (c < '0' || c > '9') return false;
  const std::size_t sp1 = line.find(' ', close);
  if (sp1 == std::string::npos) return false;
  const std::size_t sp2 = line.find(' ', sp1 + 1);
  if (sp2 == std::string::npos) return false;
  std::string body = line.substr(sp2 + 1);
  while (!body.empty() && (body.back() == '\n' || body.back() == '\r' || body.back() == ' ')) body.pop_back();
  const std::size_t hash = body.find('#');
  if (hash == std::string::npos || (hash != 3 && hash != 8)) return false;
  hal::TimestampedFrame f;
  std::uint32_t id = 0;
  for (std::size_t i = 0; i < hash; ++i) {
    const int h = hex(body[i]);
    if (h < 0) return false;
    id = id * 16u + static_cast<std::uint32_t>(h);
  }
  f.frame.id = id;
  if (hash == 8) f.frame.flags |= hal::CanFrame::kExtended;
  const std::string data = body.substr(hash + 1);
  if (data == "R") {
    f.frame.flags |= hal::CanFrame::kRemote;
  } else {
    if (data.size() % 2 != 0 || data.size() > 16) return false;
    for (std::size_t i = 0; i < data.size() / 2; ++i) {
      const int hi = hex(data[2 * i]), lo = hex(data[2 * i + 1]);
      if (hi < 0 || lo < 0) return false;
      f.frame.data[i] = static_cast<std::uint8_t>(hi * 16 + lo);
    }
    f.frame.dlc = static_cast<std::uint8_t>(data.size() / 2);
  }
  if (!f.frame.well_formed()) return false;
  f.rx_time_ns = (std::strtoll(sec.c_str(), nullptr, 10) * 1000000 + std::strtoll(usec.c_str(), nullptr, 10)) * 1000;
  out = f;
  return true;
}

std::vector<hal::TimestampedFrame> read_candump(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot read the log");
  std::vector<hal::TimestampedFrame> frames;
  std::string line;
  long n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty()) continue;
    hal::TimestampedFrame f;
    if (!parse_candump_line(line, f))
      throw std::runtime_error(path + ":" + std::to_string(n) + ": not a candump -L line");
    frames.push_back(f);
  }
  if (frames.empty()) throw std::runtime_error(path + ": no frames in the log");
  return frames;
}

}  // namespace cmpc::sil
