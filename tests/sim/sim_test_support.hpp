// Helpers shared by the simulator suites.
// Include it after every other header: CppUTest's TestHarness.h redefines `new`.
#pragma once
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <CppUTest/TestHarness.h>
// After TestHarness.h, which it needs.
#include <CppUTest/MemoryLeakWarningPlugin.h>

namespace sim_test {

// The simulator is host code built on the standard library (function-local statics, iostreams,
// threads), which CppUTest's per-test leak accounting reports as leaks. The debug preset's
// LeakSanitizer checks the whole process instead.
struct HostHeap {
  static void setup() { MemoryLeakWarningPlugin::saveAndDisableNewDeleteOverloads(); }
  static void teardown() { MemoryLeakWarningPlugin::restoreNewDeleteOverloads(); }
};

// A fresh directory under the system's temporary directory, removed by the destructor.
class TempDir {
 public:
  explicit TempDir(const std::string& name) {
    path_ = std::filesystem::temp_directory_path() / ("cmpc_sim_test_" + name + "_" + std::to_string(static_cast<long>(::getpid())));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  std::string str() const { return path_.string(); }
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

inline std::string read_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

inline void write_file(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

}  // namespace sim_test
