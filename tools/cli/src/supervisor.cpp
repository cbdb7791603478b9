#include "nadine/cli/supervisor.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <thread>

namespace nadine::cli {

namespace {
const int kColors[] = {32, 33, 34, 35, 36, 91, 92, 93, 94, 95, 96};
}

Supervisor::Supervisor(std::vector<ChildSpec> children, SupervisorOptions options, std::ostream& out)
    : options_(options), out_(out) {
  int i = 0;
  for (auto& spec : children) {
    Child c;
    c.spec = std::move(spec);
    c.color = kColors[i++ % (sizeof(kColors) / sizeof(kColors[0]))];
    children_.push_back(std::move(c));
  }
}

Supervisor::~Supervisor() { stop_all(); }

void Supervisor::line(const Child& child, const std::string& text) {
  if (options_.color) {
    out_ << "\033[" << child.color << "m" << child.spec.name << " |\033[0m " << text << "\n";
  } else {
    out_ << child.spec.name << " | " << text << "\n";
  }
  out_.flush();
}

void Supervisor::spawn(Child& child) {
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) {
    line(child, std::string("cannot create a pipe: ") + std::strerror(errno));
    return;
  }
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) {
    line(child, std::string("cannot fork: ") + std::strerror(errno));
    close(fds[0]);
    close(fds[1]);
    return;
  }
  if (pid == 0) {
    // Child: its own process group, so a Ctrl-C in the terminal reaches only the supervisor,
    // which then stops the children in order.
    setpgid(0, 0);
    // A supervisor that dies without stopping its children (SIGKILL) must not leave a robot
    // running: the kernel sends them SIGTERM. (Tied to the forking thread, which lives as long as
    // the supervisor polls.)
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != parent) _exit(1);  // it died before prctl took effect
    dup2(fds[1], STDOUT_FILENO);
    dup2(fds[1], STDERR_FILENO);
    // NADINE_KEYSTORE (and the config's dds.keystore) reach every child as they are; an identity
    // exported for the CLI must not: each child runs as its own (run_service: the service name).
    unsetenv("NADINE_IDENTITY");
    std::vector<char*> argv;
    for (auto& a : child.spec.argv) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    std::fprintf(stderr, "cannot start %s: %s\n", argv[0], std::strerror(errno));
    _exit(127);
  }
  setpgid(pid, pid);  // also here, so a kill(-pid) right after fork cannot miss the group
  close(fds[1]);
  fcntl(fds[0], F_SETFL, O_NONBLOCK);
  child.pid = pid;
  child.out_fd = fds[0];
  child.started = Clock::now();
  child.waiting_restart = false;
  line(child, "started (pid " + std::to_string(pid) + ")");
}

void Supervisor::start_all() {
  for (auto& c : children_) {
    if (c.pid == 0 && !c.finished) spawn(c);
  }
}

void Supervisor::forward(Child& child, bool flush_all) {
  if (child.out_fd < 0) return;
  char buffer[4096];
  while (true) {
    const ssize_t n = read(child.out_fd, buffer, sizeof(buffer));
    if (n > 0) {
      child.pending.append(buffer, static_cast<std::size_t>(n));
      continue;
    }
    if (n == 0) {  // the child closed its end
      close(child.out_fd);
      child.out_fd = -1;
      flush_all = true;
    }
    break;
  }
  std::size_t at;
  while ((at = child.pending.find('\n')) != std::string::npos) {
    line(child, child.pending.substr(0, at));
    child.pending.erase(0, at + 1);
  }
  if (flush_all && !child.pending.empty()) {
    line(child, child.pending);
    child.pending.clear();
  }
}

void Supervisor::reap() {
  for (auto& c : children_) {
    if (c.pid == 0) continue;
    int status = 0;
    const pid_t r = waitpid(c.pid, &status, WNOHANG);
    if (r != c.pid) continue;
    forward(c, true);
    if (c.out_fd >= 0) {
      close(c.out_fd);
      c.out_fd = -1;
    }
    c.pid = 0;
    const bool clean = WIFEXITED(status) && WEXITSTATUS(status) == 0;
    std::string how = WIFSIGNALED(status) ? "killed by signal " + std::to_string(WTERMSIG(status))
                                          : "exited with status " + std::to_string(WEXITSTATUS(status));
    if (clean || !c.spec.restart || (WIFEXITED(status) && WEXITSTATUS(status) == 2)) {
      // Exit 2 is a config error: restarting would only repeat it.
      c.finished = true;
      if (WIFEXITED(status) && WEXITSTATUS(status) == 2 && !config_failure_) config_failure_ = c.spec.name;
      line(c, how + (clean ? "" : "; not restarted"));
      continue;
    }
    const auto ran = Clock::now() - c.started;
    if (ran >= options_.stable_after) c.consecutive_failures = 0;
    auto delay = options_.initial_backoff * (1 << std::min(c.consecutive_failures, 10));
    if (delay > options_.max_backoff) delay = options_.max_backoff;
    c.consecutive_failures++;
    c.restart_at = Clock::now() + delay;
    c.waiting_restart = true;
    line(c, how + "; restarting in " + std::to_string(delay.count()) + " ms");
  }
}

void Supervisor::poll(std::chrono::milliseconds timeout) {
  std::vector<pollfd> fds;
  for (auto& c : children_) {
    if (c.out_fd >= 0) fds.push_back({c.out_fd, POLLIN, 0});
  }
  if (!fds.empty()) {
    ::poll(fds.data(), fds.size(), static_cast<int>(timeout.count()));
  } else {
    std::this_thread::sleep_for(timeout);
  }
  for (auto& c : children_) forward(c, false);
  reap();
  const auto now = Clock::now();
  for (auto& c : children_) {
    if (c.waiting_restart && now >= c.restart_at) {
      c.restarts++;
      spawn(c);
    }
  }
}

void Supervisor::stop_all() {
  for (auto& c : children_) {
    c.waiting_restart = false;
    c.finished = true;
    if (c.pid > 0) kill(-c.pid, SIGTERM);  // the whole group: a shell wrapper and what it started
  }
  const auto deadline = Clock::now() + options_.grace;
  while (Clock::now() < deadline) {
    bool any = false;
    for (auto& c : children_) {
      if (c.pid == 0) continue;
      int status = 0;
      if (waitpid(c.pid, &status, WNOHANG) == c.pid) {
        forward(c, true);
        line(c, "stopped");
        c.pid = 0;
      } else {
        any = true;
      }
    }
    if (!any) break;
    for (auto& c : children_) forward(c, false);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  for (auto& c : children_) {
    if (c.pid == 0) continue;
    line(c, "did not stop within the grace period: SIGKILL");
    kill(-c.pid, SIGKILL);
    int status = 0;
    waitpid(c.pid, &status, 0);
    c.pid = 0;
  }
  for (auto& c : children_) {
    if (c.out_fd >= 0) {
      forward(c, true);
      close(c.out_fd);
      c.out_fd = -1;
    }
  }
}

pid_t Supervisor::pid_of(const std::string& name) const {
  for (const auto& c : children_) {
    if (c.spec.name == name) return c.pid;
  }
  return 0;
}

int Supervisor::restarts_of(const std::string& name) const {
  for (const auto& c : children_) {
    if (c.spec.name == name) return c.restarts;
  }
  return 0;
}

bool Supervisor::all_running() const {
  for (const auto& c : children_) {
    if (c.pid == 0) return false;
  }
  return true;
}

}  // namespace nadine::cli
