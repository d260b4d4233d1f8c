// cmpc-fw's process plumbing: stop signals, CPU pinning, SCHED_FIFO, locked and prefaulted memory,
// the systemd watchdog and the summary line.
#include <sched.h>
#include <sys/mman.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>

#include "cmpc_fw_linux/fw_runner.hpp"

namespace cmpc::fw::host {

namespace {
volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

// Touches this many bytes of stack below the caller so that the loop's deepest frames never take a
// page fault (with mlockall they stay resident). The loop needs far less (the bare-metal images
// measure about 10 KiB); 256 KiB is a margin that costs nothing.
constexpr std::size_t kPrefaultStackBytes = 256 * 1024;

[[gnu::noinline]] void prefault_stack() {
  volatile unsigned char buf[kPrefaultStackBytes];
  for (std::size_t i = 0; i < sizeof buf; i += 4096) buf[i] = 0;
}
}  // namespace

void install_stop_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

bool stop_requested() { return g_stop != 0; }

void pin_cpu(int cpu, const char* name) {
  if (cpu < 0) return;
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  if (sched_setaffinity(0, sizeof set, &set) != 0)
    std::fprintf(stderr, "%s: warning: CPU %d not applied: %s\n", name, cpu, std::strerror(errno));
}

void enter_realtime(const RealtimeSection& rt, const char* name) {
  bool locked = false;
  if (rt.lock_memory) {
    locked = mlockall(MCL_CURRENT | MCL_FUTURE) == 0;
    if (!locked) std::fprintf(stderr, "%s: warning: mlockall not applied: %s\n", name, std::strerror(errno));
    prefault_stack();
  }
  sched_param sp{};
  sp.sched_priority = rt.priority;
  const bool fifo = sched_setscheduler(0, SCHED_FIFO, &sp) == 0;
  if (!fifo)
    std::fprintf(stderr, "%s: warning: SCHED_FIFO priority %d not applied: %s\n", name, rt.priority,
                 std::strerror(errno));
  // What did apply, in one line (an operator checks it as the warnings).
  if (fifo && locked) std::fprintf(stderr, "%s: real-time: SCHED_FIFO priority %d, memory locked, stack prefaulted\n", name, rt.priority);
  else if (fifo) std::fprintf(stderr, "%s: real-time: SCHED_FIFO priority %d\n", name, rt.priority);
  else if (locked) std::fprintf(stderr, "%s: real-time: memory locked, stack prefaulted\n", name);
}

SystemdWatchdog::SystemdWatchdog() {
  const char* sock = std::getenv("NOTIFY_SOCKET");
  if (sock == nullptr || sock[0] == '\0') return;
  const std::size_t len = std::strlen(sock);
  if ((sock[0] != '/' && sock[0] != '@') || len >= sizeof path_) return;
  std::memcpy(path_, sock, len);
  if (path_[0] == '@') path_[0] = '\0';  // an abstract socket
  path_len_ = static_cast<unsigned>(len);
  // Non-blocking: a notify queue that is full (nobody reading it) drops a kick, never stalls the loop.
  fd_ = socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (const char* usec = std::getenv("WATCHDOG_USEC")) {
    char* end = nullptr;
    const long long us = std::strtoll(usec, &end, 10);
    if (end != usec && *end == '\0' && us > 0 && us < 3600LL * 1000000) interval_ns_ = us * 1000 / 2;
  }
}

SystemdWatchdog::~SystemdWatchdog() {
  if (fd_ >= 0) close(fd_);
}

bool SystemdWatchdog::send(const char* message) {
  if (fd_ < 0) return false;
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::memcpy(addr.sun_path, path_, path_len_);
  const auto addr_len = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + path_len_);
  return sendto(fd_, message, std::strlen(message), MSG_NOSIGNAL | MSG_DONTWAIT, reinterpret_cast<const sockaddr*>(&addr), addr_len) >= 0;
}

void SystemdWatchdog::ready() { (void)send("READY=1"); }

void SystemdWatchdog::tick(std::int64_t now_ns) {
  if (interval_ns_ <= 0 || now_ns - last_ns_ < interval_ns_) return;
  last_ns_ = now_ns;
  if (send("WATCHDOG=1")) ++kicks_;
}

void print_summary(const LoopCounters& c, const ScheduleCounters& sc, const ComputeStats& cs, const PeriodStats& period,
                   const PeriodStats& jitter, std::int64_t period_ns, std::uint64_t fault_ticks, std::uint16_t flags_seen,
                   const std::string& note, const hal::CanBus& bus, const char* bus_name) {
  using ull = unsigned long long;
  // The bus as the controller saw it (what a board's fault handling lives on).
  const hal::CanBusStats& b = bus.stats();
  char bus_note[256];
  std::snprintf(bus_note, sizeof bus_note,
                "; bus %s %s: error frames %llu, warning %llu passive %llu bus-off %llu, TEC %u REC %u, recoveries %llu "
                "(%llu attempts), sends refused %llu, rx overflows %llu",
                bus_name, hal::to_string(bus.state()), static_cast<ull>(b.error_frames), static_cast<ull>(b.warning_events),
                static_cast<ull>(b.passive_events), static_cast<ull>(b.bus_off_events),
                static_cast<unsigned>(b.tx_error_counter), static_cast<unsigned>(b.rx_error_counter),
                static_cast<ull>(b.recoveries), static_cast<ull>(c.recovery_attempts), static_cast<ull>(b.tx_rejected),
                static_cast<ull>(b.rx_overflows));
  std::printf("cmpc-fw: ticks %llu, missed periods %llu, overruns %llu, fault ticks %llu (flags 0x%04x), safe-stop "
              "entries %llu, setpoints %llu, frames in %llu rejected %llu, tick compute median %.1f us p99 %.1f us max "
              "%.1f us; period median %.1f us max %.1f us (dt %.1f us), jitter |period - dt| median %.1f us max %.1f "
              "us%s%s\n",
              static_cast<ull>(c.ticks), static_cast<ull>(sc.missed_periods), static_cast<ull>(sc.overruns),
              static_cast<ull>(fault_ticks), static_cast<unsigned>(flags_seen), static_cast<ull>(c.safe_stop_entries),
              static_cast<ull>(c.setpoints_sent), static_cast<ull>(c.frames_received), static_cast<ull>(c.frames_rejected),
              static_cast<double>(cs.quantile_ns(0.5)) / 1e3, static_cast<double>(cs.quantile_ns(0.99)) / 1e3,
              static_cast<double>(cs.max_ns()) / 1e3, static_cast<double>(period.quantile_ns(0.5)) / 1e3,
              static_cast<double>(period.max_ns()) / 1e3, static_cast<double>(period_ns) / 1e3,
              static_cast<double>(jitter.quantile_ns(0.5)) / 1e3, static_cast<double>(jitter.max_ns()) / 1e3,
              note.c_str(), bus_note);
  std::fflush(stdout);
}

}  // namespace cmpc::fw::host
