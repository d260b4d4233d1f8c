// SIGINT / SIGTERM for the host tools, one way for all of them: outputs are complete or absent.
//  - Every temporary an AtomicFile is writing is registered here (register_temp / release_temp);
//    a regular destination's temporary is never the destination itself.
//  - install_interrupt_handlers(Mode::Exit): the first signal removes the registered temporaries
//    (unlink is async-signal-safe) and ends the process with the signal's default action, so the
//    shell sees "killed by SIGINT"; files already renamed into place stay, complete.
//  - Mode::Poll: the first signal only sets a flag; a tool that checks interrupted() between its
//    steps (cmpc-sil's ticks, cmpc-replay's periods) stops there, its destructors discard what it
//    had not committed, and it exits kExitInterrupted. A second signal acts as in Mode::Exit.
#pragma once
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstddef>

namespace cmpc::tools {

inline constexpr int kExitInterrupted = 130;  // 128 + SIGINT, as a shell reports it

enum class InterruptMode { Exit, Poll };

namespace interrupt_detail {
inline constexpr std::size_t kSlots = 32;
inline std::atomic<const char*> g_temps[kSlots];
inline volatile std::sig_atomic_t g_signal = 0;
inline volatile std::sig_atomic_t g_poll = 0;

inline void remove_temps() {
  for (auto& slot : g_temps) {
    const char* p = slot.load();
    if (p) (void)::unlink(p);
  }
}

inline void on_stop_signal(int sig) {
  const bool first = g_signal == 0;
  g_signal = sig;
  if (first && g_poll) return;  // the tool stops at its next step
  remove_temps();
  ::signal(sig, SIG_DFL);
  ::raise(sig);
}
}  // namespace interrupt_detail

// The tool's stop signals; call once at the start of main.
inline void install_interrupt_handlers(InterruptMode mode) {
  interrupt_detail::g_poll = mode == InterruptMode::Poll ? 1 : 0;
  struct sigaction sa {};
  sa.sa_handler = interrupt_detail::on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

// True once SIGINT or SIGTERM came (Mode::Poll).
inline bool interrupted() { return interrupt_detail::g_signal != 0; }
inline int interrupt_signal() { return interrupt_detail::g_signal; }

// A temporary file a signal must remove; `path` must stay valid until release_temp(path).
// Returns false when every slot is taken (the file is then only removed by its owner).
inline bool register_temp(const char* path) {
  for (auto& slot : interrupt_detail::g_temps) {
    const char* expected = nullptr;
    if (slot.compare_exchange_strong(expected, path)) return true;
  }
  return false;
}

inline void release_temp(const char* path) {
  for (auto& slot : interrupt_detail::g_temps) {
    const char* expected = path;
    if (slot.compare_exchange_strong(expected, nullptr)) return;
  }
}

}  // namespace cmpc::tools
