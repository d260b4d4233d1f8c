// cmpc-fw --rt (firmware/linux's enter_realtime): SCHED_FIFO at the configured priority, memory
// locked (mlockall) and the stack prefaulted, or, where the process may not, one warning naming
// the step, and the run goes on. Each case runs in a child process (the test runner keeps its own
// scheduling) and is judged against what the kernel allows here, probed first in another child:
// permitted -> applied, and one line saying so; refused -> the warning. Neither branch passes on a no-op.
// Under AddressSanitizer (host-debug) the memory-lock case is left out: mlockall would try to
// lock the sanitizer's terabytes of shadow mappings; host-release runs it.
#include <sched.h>
#include <sys/mman.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>

#include "cmpc_fw_linux/fw_runner.hpp"

#include <CppUTest/TestHarness.h>

namespace {

struct ChildResult {
  int policy = -1;
  int priority = -1;
  long locked_kb = -1;  // /proc/self/status VmLck
  std::string stderr_text;
  bool ok = false;      // the child ran and reported
};

long locked_kb_of_self() {
  std::ifstream s("/proc/self/status");
  std::string line;
  while (std::getline(s, line))
    if (line.rfind("VmLck:", 0) == 0) return std::strtol(line.c_str() + 6, nullptr, 10);
  return -1;
}

std::string read_all(int fd) {
  std::string s;
  char b[512];
  ssize_t n;
  while ((n = read(fd, b, sizeof b)) > 0) s.append(b, static_cast<std::size_t>(n));
  return s;
}

// Runs `body` in a child with stderr captured; the child reports its scheduling and VmLck.
template <typename Body>
ChildResult in_child(Body body) {
  int report[2], err[2];
  ChildResult r;
  if (pipe(report) != 0 || pipe(err) != 0) return r;
  std::fflush(nullptr);
  const pid_t pid = fork();
  if (pid == 0) {
    close(report[0]);
    close(err[0]);
    dup2(err[1], STDERR_FILENO);
    body();
    sched_param sp{};
    sched_getparam(0, &sp);
    char line[96];
    const int n = std::snprintf(line, sizeof line, "%d %d %ld\n", sched_getscheduler(0), sp.sched_priority, locked_kb_of_self());
    (void)!write(report[1], line, static_cast<std::size_t>(n));
    _exit(0);
  }
  close(report[1]);
  close(err[1]);
  const std::string rep = read_all(report[0]);
  r.stderr_text = read_all(err[0]);
  close(report[0]);
  close(err[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  r.ok = WIFEXITED(status) && WEXITSTATUS(status) == 0 &&
         std::sscanf(rep.c_str(), "%d %d %ld", &r.policy, &r.priority, &r.locked_kb) == 3;
  return r;
}

// Whether the kernel lets this process do it, asked directly (not through the code under test).
bool fifo_permitted() {
  return in_child([] {
           sched_param sp{};
           sp.sched_priority = 1;
           if (sched_setscheduler(0, SCHED_FIFO, &sp) != 0) std::fputs("refused\n", stderr);
         }).stderr_text.empty();
}

}  // namespace

TEST_GROUP(RealtimePlumbing){};

TEST(RealtimePlumbing, SchedFifoAtTheConfiguredPriorityOrOneWarning) {
  cmpc::fw::RealtimeSection rt{};
  rt.priority = 7;
  rt.lock_memory = false;
  const ChildResult r = in_child([&] { cmpc::fw::host::enter_realtime(rt, "cmpc-fw"); });
  CHECK_TRUE(r.ok);
  if (fifo_permitted()) {
    LONGS_EQUAL(SCHED_FIFO, r.policy);
    LONGS_EQUAL(7, r.priority);
    STRCMP_EQUAL("cmpc-fw: real-time: SCHED_FIFO priority 7\n", r.stderr_text.c_str());
  } else {
    LONGS_EQUAL(SCHED_OTHER, r.policy);
    STRCMP_CONTAINS("cmpc-fw: warning: SCHED_FIFO priority 7 not applied", r.stderr_text.c_str());
  }
}

#if !defined(__SANITIZE_ADDRESS__)
TEST(RealtimePlumbing, MemoryLockedAndStackPrefaultedOrOneWarning) {
  cmpc::fw::RealtimeSection rt{};
  rt.priority = 7;
  rt.lock_memory = true;
  const ChildResult before = in_child([] {});
  const ChildResult r = in_child([&] { cmpc::fw::host::enter_realtime(rt, "cmpc-fw"); });
  const ChildResult probe = in_child([] {
    if (mlockall(MCL_CURRENT) != 0) std::fputs("refused\n", stderr);
  });
  CHECK_TRUE(before.ok && r.ok && probe.ok);
  LONGS_EQUAL(0, before.locked_kb);
  if (probe.stderr_text.empty()) {
    // Everything mapped is locked, the prefaulted 256 KiB of stack among it.
    CHECK_TRUE(r.locked_kb >= 256);
    CHECK_FALSE(r.stderr_text.find("mlockall not applied") != std::string::npos);
    STRCMP_CONTAINS("memory locked, stack prefaulted", r.stderr_text.c_str());
  } else {
    LONGS_EQUAL(0, r.locked_kb);
    STRCMP_CONTAINS("cmpc-fw: warning: mlockall not applied", r.stderr_text.c_str());
  }
}
#endif
