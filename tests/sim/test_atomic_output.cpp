// cmpc_tools/atomic_output.hpp: an output is complete or absent. A failed write (full device), an
// exception before commit() and a directory as destination leave no file and no temporary, and
// keep a previous file as it was.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include "cmpc_tools/atomic_output.hpp"

#include "sim_test_support.hpp"  // last: CppUTest redefines new

namespace {
std::string read_all(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}
int entries(const std::string& dir) {
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    (void)e;
    ++n;
  }
  return n;
}
}  // namespace

TEST_GROUP(AtomicOutput) {
  void setup() override { sim_test::HostHeap::setup(); }
  void teardown() override { sim_test::HostHeap::teardown(); }
};

TEST(AtomicOutput, CommitWritesTheWholeFile) {
  sim_test::TempDir dir("atomic_ok");
  const std::string path = dir.file("a.csv");
  cmpc::tools::AtomicFile f(path);
  f.printf("%d,%s\n", 1, "x");
  f.stream() << std::string(100000, 'a');
  CHECK(!std::filesystem::exists(path));  // nothing at the destination before commit
  f.commit();
  STRCMP_EQUAL(("1,x\n" + std::string(100000, 'a')).c_str(), read_all(path).c_str());
  LONGS_EQUAL(1, entries(dir.str()));
}

TEST(AtomicOutput, FullDeviceThrowsAtCommit) {
  bool threw = false;
  try {
    cmpc::tools::AtomicFile f("/dev/full");
    f.write(std::string(1 << 16, 'x'));
    f.commit();
  } catch (const std::runtime_error& e) {
    threw = std::string(e.what()).find("error writing /dev/full") != std::string::npos;
  }
  CHECK(threw);
}

TEST(AtomicOutput, ExceptionBeforeCommitLeavesThePreviousFile) {
  sim_test::TempDir dir("atomic_abort");
  const std::string path = dir.file("a.csv");
  cmpc::tools::write_file_atomically(path, "old\n");
  try {
    cmpc::tools::AtomicFile f(path);
    f.write("new, half a row");
    throw std::runtime_error("stop");
  } catch (const std::runtime_error&) {
  }
  STRCMP_EQUAL("old\n", read_all(path).c_str());
  LONGS_EQUAL(1, entries(dir.str()));  // no temporary left
}

TEST(AtomicOutput, DirectoryIsRefusedWithItsName) {
  sim_test::TempDir dir("atomic_dir");
  bool threw = false;
  try {
    cmpc::tools::AtomicFile f(dir.str());
  } catch (const std::runtime_error& e) {
    threw = std::string(e.what()).find("is a directory") != std::string::npos;
  }
  CHECK(threw);
}
