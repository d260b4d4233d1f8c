// One run owns its output directory. A run claims the directory before it writes anything:
//  - it takes an exclusive lock (flock on DIR/.cmpc-lock, released when the process ends), so a
//    second run into the same directory at the same time is refused, not interleaved;
//  - a directory holding anything besides the lock and the manifest is refused unless `force`;
//  - with `force`, the files the previous run listed in its manifest (DIR/.cmpc-files) and the
//    paths the caller names (what this run will rewrite; "*.csv" names every top-level .csv) are
//    removed first, so nothing of an older run is left to be mistaken for this one's.
// At the end, the run lists what it wrote in the manifest (written atomically).
#pragma once
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

#include "cmpc_tools/atomic_output.hpp"

namespace cmpc::tools {

class OutputDirError : public std::runtime_error {
 public:
  enum class Kind { NotEmpty, Busy, Io };
  OutputDirError(Kind kind, const std::string& what) : std::runtime_error(what), kind_(kind) {}
  Kind kind() const { return kind_; }

 private:
  Kind kind_;
};

class OutputDirClaim {
 public:
  static constexpr const char* kLockName = ".cmpc-lock";
  static constexpr const char* kManifestName = ".cmpc-files";

  OutputDirClaim(const std::string& dir, bool force, const std::vector<std::string>& will_rewrite) : dir_(dir) {
    namespace fs = std::filesystem;
    std::error_code ec;
    fs::create_directories(dir_, ec);
    if (ec || !fs::is_directory(dir_))
      throw OutputDirError(OutputDirError::Kind::Io, dir_ + ": cannot create the output directory" +
                                                         (ec ? ": " + ec.message() : std::string()));
    const std::string lock = dir_ + "/" + kLockName;
    fd_ = ::open(lock.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0)
      throw OutputDirError(OutputDirError::Kind::Io, dir_ + ": cannot create " + kLockName + ": " + std::strerror(errno));
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      ::close(fd_);
      fd_ = -1;
      throw OutputDirError(OutputDirError::Kind::Busy,
                           dir_ + ": output directory in use by another run (locked); wait or choose another --out");
    }
    bool empty = true;
    for (const auto& e : fs::directory_iterator(dir_, ec)) {
      const std::string name = e.path().filename().string();
      if (name != kLockName && name != kManifestName) empty = false;
    }
    if (!empty && !force)
      throw OutputDirError(OutputDirError::Kind::NotEmpty,
                           dir_ + ": output directory is not empty; pass --force to replace a previous run's files");
    if (force) {
      std::ifstream manifest(dir_ + "/" + kManifestName);
      std::string line;
      while (std::getline(manifest, line))
        if (safe_relative(line)) fs::remove(dir_ + "/" + line, ec);
      for (const std::string& p : will_rewrite) {
        if (p.size() > 1 && p[0] == '*') {  // "*.csv": every top-level file with that ending
          const std::string suffix = p.substr(1);
          std::vector<fs::path> doomed;
          for (const auto& e : fs::directory_iterator(dir_, ec)) {
            const std::string name = e.path().filename().string();
            if (e.is_regular_file(ec) && name.size() >= suffix.size() &&
                name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0)
              doomed.push_back(e.path());
          }
          for (const auto& d : doomed) fs::remove(d, ec);
        } else if (safe_relative(p)) {
          fs::remove_all(dir_ + "/" + p, ec);
        }
      }
      fs::remove(dir_ + "/" + kManifestName, ec);
    }
  }
  OutputDirClaim(const OutputDirClaim&) = delete;
  OutputDirClaim& operator=(const OutputDirClaim&) = delete;
  ~OutputDirClaim() {
    if (fd_ >= 0) ::close(fd_);
  }

  const std::string& dir() const { return dir_; }
  std::string path(const std::string& relative) const { return dir_ + "/" + relative; }
  void record(const std::string& relative) { files_.push_back(relative); }
  const std::vector<std::string>& files() const { return files_; }
  void write_manifest() const {
    std::string text;
    for (const std::string& f : files_) text += f + "\n";
    write_file_atomically(dir_ + "/" + kManifestName, text);
  }

 private:
  // Manifest lines are paths inside the directory: no absolute path, no "..".
  static bool safe_relative(const std::string& p) {
    if (p.empty() || p.front() == '/') return false;
    for (const auto& part : std::filesystem::path(p))
      if (part == "..") return false;
    return true;
  }

  std::string dir_;
  int fd_ = -1;
  std::vector<std::string> files_;
};

}  // namespace cmpc::tools
