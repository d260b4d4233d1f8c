// Every output complete or absent: a file is written to a temporary name beside its destination,
// checked after flush and close, and only then renamed into place. On any failure (full disk,
// I/O error, an exception before commit()) the temporary is removed and the destination is left as
// it was. A destination that exists and is not a regular file (/dev/full, /dev/stdout, a FIFO) is
// written in place, since it cannot be renamed onto; it is still checked after flush and close.
//
// Usage:
//   cmpc::tools::AtomicFile f(path);      // throws std::runtime_error "cannot write PATH: reason"
//   f.stream() << ...;                    // or f.write(text) / f.printf(...)
//   f.commit();                           // throws std::runtime_error "error writing PATH: reason"
//   cmpc::tools::write_file_atomically(path, text);   // the same for a string built in memory
#pragma once
#include <unistd.h>

#include <cerrno>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>

#include "cmpc_tools/interrupt.hpp"

namespace cmpc::tools {

class AtomicFile {
 public:
  // Also writes into a FIFO or device in place (a stream), never replacing it.
  explicit AtomicFile(std::string path) : path_(std::move(path)) {
    namespace fs = std::filesystem;
    std::error_code ec;
    const fs::file_status st = fs::status(path_, ec);
    in_place_ = !ec && fs::exists(st) && !fs::is_regular_file(st);
    if (fs::is_directory(st)) throw std::runtime_error("cannot write " + path_ + ": is a directory");
    temp_ = in_place_ ? path_ : path_ + ".tmp-" + std::to_string(::getpid());
    errno = 0;
    os_.open(temp_, std::ios::out | std::ios::trunc | std::ios::binary);
    if (!os_) throw std::runtime_error("cannot write " + path_ + ": " + reason(errno));
    // A signal removes the temporary (interrupt.hpp); an in-place destination is never removed.
    if (!in_place_) registered_ = register_temp(temp_.c_str());
  }
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  ~AtomicFile() { discard(); }

  std::ostream& stream() { return os_; }
  const std::string& path() const { return path_; }
  void write(std::string_view s) { os_.write(s.data(), static_cast<std::streamsize>(s.size())); }
#if defined(__GNUC__)
  __attribute__((format(printf, 2, 3)))
#endif
  void printf(const char* fmt, ...) {
    char buf[512];
    std::va_list ap;
    va_start(ap, fmt);
    const int n = std::vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    if (n < 0) {
      os_.setstate(std::ios::badbit);
    } else if (static_cast<std::size_t>(n) < sizeof buf) {
      write(std::string_view(buf, static_cast<std::size_t>(n)));
    } else {
      std::string big(static_cast<std::size_t>(n) + 1, '\0');
      va_start(ap, fmt);
      std::vsnprintf(big.data(), big.size(), fmt, ap);
      va_end(ap);
      big.pop_back();
      write(big);
    }
  }

  // Flush, close, check, rename. After a failure the destination is untouched and nothing is left.
  void commit() {
    if (committed_) return;
    errno = 0;
    os_.flush();
    const bool flushed = static_cast<bool>(os_);
    const int flush_errno = errno;
    os_.close();
    if (!flushed || !os_) {
      const std::string why = reason(flush_errno ? flush_errno : errno);
      discard();
      throw std::runtime_error("error writing " + path_ + ": " + why);
    }
    if (!in_place_) {
      std::error_code ec;
      std::filesystem::rename(temp_, path_, ec);
      if (ec) {
        discard();
        throw std::runtime_error("error writing " + path_ + ": cannot rename into place: " + ec.message());
      }
    }
    release();
    committed_ = true;
  }

 private:
  static std::string reason(int e) { return e ? std::strerror(e) : "I/O error"; }
  void discard() {
    if (committed_) return;
    if (os_.is_open()) os_.close();
    if (!in_place_) {
      std::error_code ec;
      std::filesystem::remove(temp_, ec);
    }
    release();
    committed_ = true;  // nothing more to do
  }

  void release() {
    if (registered_) release_temp(temp_.c_str());
    registered_ = false;
  }

  std::string path_;
  std::string temp_;
  std::ofstream os_;
  bool in_place_ = false;
  bool registered_ = false;
  bool committed_ = false;
};

inline void write_file_atomically(const std::string& path, std::string_view content) {
  AtomicFile f(path);
  f.write(content);
  f.commit();
}

}  // namespace cmpc::tools
