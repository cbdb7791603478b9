#pragma once
// What the whole-mesh benchmarks (bench_e2e, bench_turn_taking) share: the mesh runs as a child
// process (nadine-demo) whose stdout is read line by line, and percentiles of the samples.
#include <sys/types.h>

#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

namespace nadine::demo::bench {

// A child process whose stdout we read line by line.
struct Child {
  pid_t pid = -1;
  FILE* out = nullptr;
  // Reads lines until one contains `marker` (copied to `line_out`), or `timeout` or EOF.
  bool read_until(const std::string& marker, std::string* line_out, std::chrono::seconds timeout);
  // SIGINT, drain the pipe, reap.
  void stop();
};

// argv[0] is a path; `env` entries ("K=V") are added to the child's environment. Its stdin is
// /dev/null, and the kernel sends it SIGTERM if this benchmark dies.
Child spawn(const std::vector<std::string>& argv, const std::vector<std::string>& env);

// The p-th percentile (0..100) of `samples`, linear between ranks; 0 when empty.
double percentile(std::vector<double> samples, double p);

}  // namespace nadine::demo::bench
