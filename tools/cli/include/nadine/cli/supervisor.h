#pragma once
// The process supervisor behind `nadine up`: starts each service as a child process, prefixes and
// colours its output, restarts one that crashed with exponential backoff, and stops them all
// with SIGTERM, then SIGKILL after a grace period. No DDS here: liveness is the process itself.
#include <sys/types.h>

#include <chrono>
#include <functional>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

namespace nadine::cli {

struct ChildSpec {
  std::string name;               // "affect-engine"
  std::vector<std::string> argv;  // executable path first
  bool restart = true;            // restart when it exits with an error or a signal
};

struct SupervisorOptions {
  std::chrono::milliseconds initial_backoff{500};
  std::chrono::milliseconds max_backoff{10000};
  std::chrono::milliseconds stable_after{10000};  // a run this long resets the backoff
  std::chrono::milliseconds grace{5000};          // SIGTERM → SIGKILL
  bool color = true;
};

class Supervisor {
 public:
  using Clock = std::chrono::steady_clock;
  Supervisor(std::vector<ChildSpec> children, SupervisorOptions options, std::ostream& out);
  ~Supervisor();

  void start_all();
  // One step: forwards available output, reaps exited children, starts due restarts. Waits at
  // most `timeout` for output.
  void poll(std::chrono::milliseconds timeout);
  // SIGTERM to all, wait up to the grace period, then SIGKILL whatever is left.
  void stop_all();

  pid_t pid_of(const std::string& name) const;   // 0 when not running
  int restarts_of(const std::string& name) const;
  bool all_running() const;
  // The first child that exited with status 2 (a config error: not restarted), if any.
  std::optional<std::string> config_failure() const { return config_failure_; }

 private:
  struct Child {
    ChildSpec spec;
    pid_t pid = 0;
    int out_fd = -1;
    std::string pending;          // a partial line of output
    int restarts = 0;
    int consecutive_failures = 0;
    Clock::time_point started{};
    Clock::time_point restart_at{};
    bool waiting_restart = false;
    bool finished = false;        // exited 0, or gave up: not restarted
    int color = 0;
  };
  void spawn(Child& child);
  void forward(Child& child, bool flush_all);
  void reap();
  void line(const Child& child, const std::string& text);

  std::vector<Child> children_;
  SupervisorOptions options_;
  std::ostream& out_;
  std::optional<std::string> config_failure_;
};

}  // namespace nadine::cli
