#include "bench_child.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>

namespace nadine::demo::bench {

bool Child::read_until(const std::string& marker, std::string* line_out, std::chrono::seconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  char buf[4096];
  while (std::chrono::steady_clock::now() < end && fgets(buf, sizeof(buf), out)) {
    const std::string line = buf;
    if (line.find(marker) != std::string::npos) {
      if (line_out) *line_out = line;
      return true;
    }
  }
  return false;
}

void Child::stop() {
  if (pid <= 0) return;
  ::kill(pid, SIGINT);
  // Drain so the child never blocks on a full pipe while shutting down.
  char buf[4096];
  while (out && fgets(buf, sizeof(buf), out)) {
  }
  int status = 0;
  waitpid(pid, &status, 0);
  if (out) fclose(out);
  pid = -1;
  out = nullptr;
}

Child spawn(const std::vector<std::string>& argv, const std::vector<std::string>& env) {
  int fds[2];
  Child c;
  if (pipe(fds) != 0) return c;
  const pid_t parent = getpid();
  c.pid = fork();
  if (c.pid == 0) {
    // The benchmark killed must not leave its mesh running: the kernel sends SIGTERM, which
    // nadine-demo answers by stopping its services.
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != parent) _exit(1);
    dup2(fds[1], STDOUT_FILENO);
    // Not this terminal: nadine-demo --keep-running would take what is typed here as speech.
    const int devnull = open("/dev/null", O_RDONLY);
    if (devnull >= 0) dup2(devnull, STDIN_FILENO);
    close(fds[0]);
    close(fds[1]);
    for (const auto& e : env) putenv(strdup(e.c_str()));
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    execv(args[0], args.data());
    _exit(127);
  }
  close(fds[1]);
  c.out = fdopen(fds[0], "r");
  return c;
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const double rank = p / 100.0 * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(rank);
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (v[hi] - v[lo]) * (rank - static_cast<double>(lo));
}

}  // namespace nadine::demo::bench
