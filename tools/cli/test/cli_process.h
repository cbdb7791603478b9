#pragma once
// A program of the build run to its end (or killed after a deadline) for the CLI tests: exit code
// and everything it printed. Each test binary runs in its own network namespace (nadine_dds_test).
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <string>
#include <vector>

namespace nadine::cli_test {

inline std::string bin(const std::string& program) {
  const char* dir = std::getenv("NADINE_BIN_DIR");
  return (dir ? std::string(dir) : std::string(NADINE_BINARY_DIR) + "/bin") + "/" + program;
}

struct Finished {
  int code = -1;       // exit status; -1 when it was still running at the deadline (then killed)
  std::string output;  // stdout and stderr, interleaved
};

// `env` entries ("NAME=value") are added to this process's environment for the child.
inline Finished run(const std::vector<std::string>& argv, std::chrono::milliseconds deadline = std::chrono::seconds(30),
                    const std::vector<std::string>& env = {}, const std::string& input = "") {
  int out[2], in[2];
  if (pipe2(out, O_CLOEXEC) != 0 || pipe2(in, O_CLOEXEC) != 0) return {};
  const pid_t pid = fork();
  if (pid == 0) {
    setpgid(0, 0);
    dup2(in[0], STDIN_FILENO);
    dup2(out[1], STDOUT_FILENO);
    dup2(out[1], STDERR_FILENO);
    for (const auto& e : env) putenv(const_cast<char*>(e.c_str()));
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    execv(args[0], args.data());
    _exit(127);
  }
  close(out[1]);
  close(in[0]);
  if (!input.empty()) (void)!write(in[1], input.data(), input.size());
  close(in[1]);
  Finished result;
  const auto end = std::chrono::steady_clock::now() + deadline;
  bool timed_out = false;
  char buffer[4096];
  while (true) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(end - std::chrono::steady_clock::now());
    if (left.count() <= 0) {
      timed_out = true;
      break;
    }
    pollfd fd{out[0], POLLIN, 0};
    if (poll(&fd, 1, static_cast<int>(left.count())) <= 0) continue;
    const ssize_t n = read(out[0], buffer, sizeof(buffer));
    if (n <= 0) break;  // every writer closed: the program (and what it started) ended
    result.output.append(buffer, static_cast<std::size_t>(n));
  }
  if (timed_out) {
    kill(-pid, SIGTERM);
    usleep(500000);
    kill(-pid, SIGKILL);
  }
  close(out[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  result.code = timed_out ? -1 : (WIFEXITED(status) ? WEXITSTATUS(status) : -1);
  return result;
}

// A long-running program (nadine up) in the background; stop() sends SIGTERM and reaps it.
class Background {
 public:
  Background(const std::vector<std::string>& argv, const std::string& log) {
    pid_ = fork();
    if (pid_ == 0) {
      const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      dup2(fd, STDOUT_FILENO);
      dup2(fd, STDERR_FILENO);
      std::vector<char*> args;
      for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
      args.push_back(nullptr);
      execv(args[0], args.data());
      _exit(127);
    }
  }
  Background(const Background&) = delete;
  Background& operator=(const Background&) = delete;
  ~Background() { stop(); }
  pid_t pid() const { return pid_; }
  int stop() {
    if (pid_ <= 0) return -1;
    kill(pid_, SIGTERM);
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

 private:
  pid_t pid_ = -1;
};

}  // namespace nadine::cli_test
