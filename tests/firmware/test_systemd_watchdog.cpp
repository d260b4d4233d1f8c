// cmpc-fw's systemd watchdog (firmware/linux's SystemdWatchdog): with $NOTIFY_SOCKET it sends
// READY=1 once and WATCHDOG=1 at half of $WATCHDOG_USEC, as sd_notify(3) datagrams on that socket
// (a path or an abstract '@' name); without the variable it does nothing; a full queue never
// blocks the loop.
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "cmpc_fw_linux/fw_runner.hpp"

#include <CppUTest/TestHarness.h>

namespace {

// A datagram socket bound to an abstract name, standing in for systemd.
class FakeSystemd {
 public:
  explicit FakeSystemd(const std::string& name) {
    fd_ = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
    sockaddr_un a{};
    a.sun_family = AF_UNIX;
    std::memcpy(a.sun_path + 1, name.data(), name.size());  // abstract: a leading NUL
    bound_ = bind(fd_, reinterpret_cast<const sockaddr*>(&a),
                  static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + 1 + name.size())) == 0;
  }
  ~FakeSystemd() { close(fd_); }
  bool bound() const { return bound_; }
  std::vector<std::string> messages() {
    std::vector<std::string> out;
    char buf[256];
    for (;;) {
      const ssize_t n = recv(fd_, buf, sizeof buf, 0);
      if (n < 0) break;
      out.emplace_back(buf, static_cast<std::size_t>(n));
    }
    return out;
  }

 private:
  int fd_ = -1;
  bool bound_ = false;
};

std::string unique_name() { return "cmpc-watchdog-test-" + std::to_string(getpid()); }

}  // namespace

TEST_GROUP(SystemdWatchdog){
  void teardown() override {
    unsetenv("NOTIFY_SOCKET");
    unsetenv("WATCHDOG_USEC");
  }
};

TEST(SystemdWatchdog, ReadyOnceThenKicksAtHalfTheInterval) {
  const std::string name = unique_name();
  FakeSystemd systemd(name);
  CHECK(systemd.bound());
  setenv("NOTIFY_SOCKET", ("@" + name).c_str(), 1);
  setenv("WATCHDOG_USEC", "200000", 1);  // 200 ms: a kick every 100 ms
  cmpc::fw::host::SystemdWatchdog w;
  CHECK(w.active());
  w.ready();
  const std::int64_t ms = 1000000;
  std::vector<std::string> got = systemd.messages();
  for (std::int64_t t = 0; t <= 1000 * ms; t += 10 * ms) {  // ticks of 10 ms for 1 s, systemd reading
    w.tick(100 * ms + t);
    for (std::string& m : systemd.messages()) got.push_back(m);
  }
  CHECK(!got.empty());
  STRCMP_EQUAL("READY=1", got.front().c_str());
  LONGS_EQUAL(static_cast<long>(got.size() - 1), static_cast<long>(w.kicks()));
  for (std::size_t i = 1; i < got.size(); ++i) STRCMP_EQUAL("WATCHDOG=1", got[i].c_str());
  // 1 s of ticks from t = 100 ms at one kick per 100 ms: 11 kicks (t = 100, 200, ..., 1100 ms).
  LONGS_EQUAL(11, static_cast<long>(w.kicks()));
}

TEST(SystemdWatchdog, NothingWithoutNotifySocket) {
  unsetenv("NOTIFY_SOCKET");
  setenv("WATCHDOG_USEC", "200000", 1);
  cmpc::fw::host::SystemdWatchdog w;
  CHECK_FALSE(w.active());
  w.ready();
  w.tick(1000000000);
  LONGS_EQUAL(0, static_cast<long>(w.kicks()));
}

TEST(SystemdWatchdog, NoKicksWithoutAnInterval) {
  const std::string name = unique_name() + "-b";
  FakeSystemd systemd(name);
  setenv("NOTIFY_SOCKET", ("@" + name).c_str(), 1);
  unsetenv("WATCHDOG_USEC");
  cmpc::fw::host::SystemdWatchdog w;
  w.ready();
  for (std::int64_t t = 0; t < 10; ++t) w.tick(t * 1000000000);
  const std::vector<std::string> got = systemd.messages();
  LONGS_EQUAL(1, static_cast<long>(got.size()));
  STRCMP_EQUAL("READY=1", got[0].c_str());
  LONGS_EQUAL(0, static_cast<long>(w.kicks()));
}

TEST(SystemdWatchdog, AFullNotifyQueueNeverBlocksTheLoop) {
  // Nobody reads: the kernel's datagram queue fills (net.unix.max_dgram_qlen) and the kicks beyond
  // it are dropped instead of blocking the tick.
  const std::string name = unique_name() + "-c";
  FakeSystemd systemd(name);
  setenv("NOTIFY_SOCKET", ("@" + name).c_str(), 1);
  setenv("WATCHDOG_USEC", "2", 1);  // a kick every tick
  cmpc::fw::host::SystemdWatchdog w;
  for (std::int64_t t = 1; t <= 5000; ++t) w.tick(t * 1000000);
  CHECK(w.kicks() > 0);
  CHECK(w.kicks() < 5000);
}
