#pragma once
// Runs nadine-demo (built beside the services in NADINE_BIN_DIR) as a child on this test's DDS
// domain and returns its exit code and output, for the whole-mesh scenario tests.
#include <stdlib.h>
#include <sys/wait.h>

#include <cstdio>
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "nadine_child.h"

namespace nadine::system_test {

struct DemoRun {
  int exit_code = -1;
  std::string output;
};

inline std::string domain() {
  const char* d = std::getenv("NADINE_DOMAIN");
  return d ? d : "42";
}

inline std::string fresh_dir(const std::string& tag) {
  // mkdtemp: a new private folder per call.
  std::string tmpl = (std::filesystem::temp_directory_path() / ("nadine-" + tag + "-XXXXXX")).string();
  return mkdtemp(tmpl.data()) ? tmpl : std::string();
}

enum class Visitors { kTyped, kThroughTheSenses };

// `env` is a prefix of VAR=value assignments ("" for none); args are appended to the demo's.
// Typed visitors by default (--text); through the senses their faces go to vision and their
// flite voices to asr-bridge.
// Without a --data-dir in `args` the run gets a fresh one, removed when the demo passed (kept to
// look at when it failed).
inline DemoRun run_demo(const std::vector<std::string>& args, const std::string& env = "",
                        Visitors visitors = Visitors::kTyped) {
  std::vector<std::string> all = args;
  std::string own_data;
  if (std::find(args.begin(), args.end(), "--data-dir") == args.end()) {
    own_data = fresh_dir("demo");
    if (!own_data.empty()) all.insert(all.end(), {"--data-dir", own_data});
  }
  std::string cmd = env + " " + bin_dir() + "/nadine-demo --once" + (visitors == Visitors::kTyped ? " --text" : "") +
                    " --domain " + domain() + " --bin-dir " + bin_dir() +
                    " --config " + NADINE_SOURCE_DIR + "/configs/demo/robot.yaml --knowledge " + NADINE_SOURCE_DIR +
                    "/configs/knowledge";
  for (const auto& a : all) cmd += " '" + a + "'";
  cmd += " 2>&1";
  DemoRun run;
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return run;
  char buf[4096];
  while (size_t n = fread(buf, 1, sizeof(buf), pipe)) run.output.append(buf, n);
  const int status = pclose(pipe);
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  if (run.exit_code == 0 && !own_data.empty()) {
    std::error_code ignored;
    std::filesystem::remove_all(own_data, ignored);
  }
  return run;
}

inline std::string scenario(const std::string& name) { return std::string(NADINE_SOURCE_DIR) + "/configs/demo/" + name; }


}  // namespace nadine::system_test
