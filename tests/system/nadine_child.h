#pragma once
// A `nadine` command (or any built program) run as a child of a system test, its stdout and
// stderr in a log file. stop() sends SIGTERM (nadine up then stops its services) and reaps it.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace nadine::system_test {

// Where the built executables are: NADINE_BIN_DIR, else <build>/bin.
inline std::string bin_dir() {
  const char* dir = std::getenv("NADINE_BIN_DIR");
  return dir ? dir : std::string(NADINE_BINARY_DIR) + "/bin";
}

class Child {
 public:
  // argv[0] is a path; the child's output goes to `log`.
  Child(const std::vector<std::string>& argv, std::filesystem::path log) : log_(std::move(log)) {
    pid_ = fork();
    if (pid_ == 0) {
      if (std::FILE* out = std::fopen(log_.c_str(), "w")) {
        dup2(fileno(out), STDOUT_FILENO);
        dup2(fileno(out), STDERR_FILENO);
      }
      std::vector<char*> args;
      for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
      args.push_back(nullptr);
      execv(args[0], args.data());
      _exit(127);
    }
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;
  ~Child() { stop(); }

  bool started() const { return pid_ > 0; }
  // Waits for the child to exit; its exit code, -1 if it was killed or never started.
  int wait() {
    if (pid_ <= 0) return -1;
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  int stop() {
    if (pid_ > 0) kill(pid_, SIGTERM);
    return wait();
  }
  std::string output() const {
    std::ifstream in(log_);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  }

 private:
  pid_t pid_ = -1;
  std::filesystem::path log_;
};

}  // namespace nadine::system_test
