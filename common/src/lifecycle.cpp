#include "nadine/common/lifecycle.h"

#include <csignal>
#include <thread>

namespace nadine {
namespace {
volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }
}  // namespace

const char* to_string(LifecycleState state) {
  switch (state) {
    case LifecycleState::kUnconfigured: return "unconfigured";
    case LifecycleState::kInactive: return "inactive";
    case LifecycleState::kActive: return "active";
    case LifecycleState::kFinalized: return "finalized";
    case LifecycleState::kError: return "error";
  }
  return "unknown";
}

void install_stop_handlers() {
  struct sigaction action {};
  action.sa_handler = on_signal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
  std::signal(SIGPIPE, SIG_IGN);
}

bool stop_requested() { return g_stop != 0; }
void request_stop() { g_stop = 1; }

bool wait_for_stop(std::chrono::milliseconds timeout) {
  // Signals cannot notify a condition variable safely, so poll in short steps.
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (!stop_requested()) {
    const auto now = std::chrono::steady_clock::now();
    if (now >= end) return false;
    std::this_thread::sleep_for(std::min<std::chrono::steady_clock::duration>(end - now, std::chrono::milliseconds(20)));
  }
  return true;
}

}  // namespace nadine
