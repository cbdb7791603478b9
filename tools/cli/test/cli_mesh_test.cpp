// Issue 19 on a running mesh (nadine up in this test's own network namespace):
//  - 50 `nadine say` in a row, the first right after the agent comes up, get 50 answers: say waits
//    for the agent's own reader, not for any reader (the dashboard reads the topic too);
//  - a second `nadine up` on the same domain is refused and names the first one's pid;
//  - `--check-config` of every service and of `nadine up` exits 0 while the mesh runs, binds no
//    port (strace sees no bind()), opens nothing for writing and leaves the data folder as it was.
#include <sys/stat.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <thread>

#include "cli_process.h"

namespace fs = std::filesystem;
using nadine::cli_test::Background;
using nadine::cli_test::bin;
using nadine::cli_test::run;
using namespace std::chrono_literals;

namespace {

const std::vector<std::string> kLaunched = {"llm-gateway", "tool-hub", "memory-store", "affect-engine", "agent", "dashboard"};

bool has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

std::string read(const fs::path& file) {
  std::ifstream in(file);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Every file and folder under `dir` with its size and modification time, but the running mesh's
// data folder and logs and this test's traces (those change under the mesh's own hands; what the
// checks themselves do is in the strace logs).
std::map<std::string, std::string> tree(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (auto it = fs::recursive_directory_iterator(dir); it != fs::recursive_directory_iterator(); ++it) {
    const auto& entry = *it;
    const std::string name = entry.path().filename().string();
    if (name == "data" || name == "up.log" || entry.path().extension() == ".strace" || name.rfind("control.", 0) == 0) {
      if (entry.is_directory()) it.disable_recursion_pending();
      continue;
    }
    struct stat st {};
    ::lstat(entry.path().c_str(), &st);
    out[entry.path().string()] = std::to_string(st.st_size) + "@" + std::to_string(st.st_mtim.tv_sec) + "." +
                                 std::to_string(st.st_mtim.tv_nsec);
  }
  return out;
}

struct Mesh {
  fs::path dir;
  fs::path config;
  std::unique_ptr<Background> up;
};

Mesh& mesh() {
  static Mesh m = [] {
    Mesh m;
    m.dir = fs::temp_directory_path() / ("nadine-cli-mesh-" + std::to_string(::getpid()));
    fs::remove_all(m.dir);
    fs::create_directories(m.dir / "data");
    m.config = m.dir / "robot.yaml";
    std::ofstream out(m.config);
    out << "robot:\n  name: Nadine\n  data_dir: " << (m.dir / "data").string() << "\n"
        << "services:\n  grace_ms: 3000\n  launch:\n";
    for (const auto& s : kLaunched) out << "    - " << s << "\n";
    out.close();
    m.up = std::make_unique<Background>(
        std::vector<std::string>{bin("nadine"), "up", "--config", m.config.string(), "--no-knowledge"},
        (m.dir / "up.log").string());
    return m;
  }();
  return m;
}

// Until `nadine status` lists the agent active (the mesh is fresh: nothing has been said yet).
bool wait_for_agent_heartbeat() {
  for (int attempt = 0; attempt < 60; ++attempt) {
    const auto r = run({bin("nadine"), "status", "--config", mesh().config.string(), "--wait-ms", "500"}, 30s);
    std::istringstream lines(r.output);
    for (std::string line; std::getline(lines, line);) {
      if (line.rfind("agent ", 0) == 0 && has(line, "active") && !has(line, "not alive")) return true;
    }
    std::this_thread::sleep_for(500ms);
  }
  return false;
}

// The lines of an strace log that bind or listen on a socket, create, remove or rename a file or
// folder, or open one for writing (the terminal and /dev/null aside). Failed calls do not count.
std::string side_effects(const std::string& calls) {
  std::istringstream lines(calls);
  std::string offending;
  const std::regex write_open(R"re(openat\(.*"([^"]*)".*(O_WRONLY|O_RDWR|O_CREAT))re");
  for (std::string line; std::getline(lines, line);) {
    if (has(line, "= -1")) continue;
    std::smatch m;
    if (has(line, "bind(") || has(line, "listen(") || has(line, "mkdir") || has(line, "unlink") || has(line, "rename")) {
      offending += line + "\n";
    } else if (std::regex_search(line, m, write_open) && m[1] != "/dev/null" && m[1] != "/dev/tty") {
      offending += line + "\n";
    }
  }
  return offending;
}

const std::vector<std::string> kTraced = {"bind", "listen", "openat", "mkdir", "mkdirat", "unlink", "unlinkat", "rename", "renameat", "renameat2"};

std::vector<std::string> traced(const fs::path& log, const std::vector<std::string>& command) {
  std::string calls = "trace=";
  for (const auto& c : kTraced) calls += (calls.size() > 6 ? "," : "") + c;
  std::vector<std::string> argv = {"/usr/bin/strace", "-f", "-qq", "-e", calls, "-o", log.string()};
  argv.insert(argv.end(), command.begin(), command.end());
  return argv;
}

}  // namespace

TEST_CASE("50 nadine say in a row to a fresh mesh get 50 answers", "[mesh]") {
  REQUIRE(wait_for_agent_heartbeat());
  int answered = 0;
  std::string failures;
  for (int i = 0; i < 50; ++i) {
    const auto r = run({bin("nadine"), "say", "--config", mesh().config.string(), "--user", "u-say",
                        "hello, this is line " + std::to_string(i)},
                       60s);
    if (r.code == 0 && has(r.output, "robot:")) {
      ++answered;
    } else {
      failures += "line " + std::to_string(i) + " (exit " + std::to_string(r.code) + "): " + r.output + "\n";
    }
    // Into a pipe: no colour codes.
    CHECK_FALSE(has(r.output, "\033["));
  }
  INFO(failures);
  CHECK(answered == 50);
}

TEST_CASE("nadine chat sends the lines and the name, and waits for the answers", "[mesh]") {
  REQUIRE(wait_for_agent_heartbeat());
  const auto r = run({bin("nadine"), "chat", "--config", mesh().config.string(), "--user", "u-chat", "--name", "Mei"}, 60s,
                     {}, "tell me about this place\nwhat is my name?\n");
  INFO(r.output);
  CHECK(r.code == 0);
  CHECK(has(r.output, "You are u-chat, Mei."));
  // Each line answered before chat returned (the greeting may come too): piped lines go one turn at
  // a time, so the second does not interrupt the answer to the first.
  std::size_t answers = 0;
  for (std::size_t at = r.output.find("robot:"); at != std::string::npos; at = r.output.find("robot:", at + 1)) ++answers;
  CHECK(answers >= 2);
  // The name given with --name reached the agent before the first line.
  CHECK(has(r.output, "robot: Of course, you are Mei."));
  CHECK_FALSE(has(r.output, "\033["));
}

TEST_CASE("a second nadine up on the same domain is refused and says which", "[mesh]") {
  REQUIRE(wait_for_agent_heartbeat());
  const auto second = run({bin("nadine"), "up", "--config", mesh().config.string(), "--no-knowledge"}, 60s);
  INFO(second.output);
  CHECK(second.code == 1);
  CHECK(has(second.output, "already running on domain"));
  CHECK(has(second.output, "pid " + std::to_string(mesh().up->pid())));
  CHECK_FALSE(has(second.output, "started (pid"));
  // The first mesh is untouched: its log shows no restart.
  CHECK_FALSE(has(read(mesh().dir / "up.log"), "restarting in"));
}

TEST_CASE("--check-config with the mesh running exits 0 and touches nothing", "[mesh]") {
  REQUIRE(wait_for_agent_heartbeat());
  const auto before = tree(mesh().dir);
  const fs::path trace = mesh().dir / "check.strace";
  std::vector<std::vector<std::string>> checks;
  for (const auto& s : kLaunched) checks.push_back({bin(s), "--config", mesh().config.string(), "--check-config"});
  for (const std::string s : {"actuator-bridge", "sensor-gateway", "vision", "animation-engine", "asr-bridge", "actuator-sim"})
    checks.push_back({bin(s), "--config", mesh().config.string(), "--check-config"});
  checks.push_back({bin("nadine"), "up", "--config", mesh().config.string(), "--check-config"});
  checks.push_back({bin("nadine-check-config"), "--config", mesh().config.string()});
  for (const auto& check : checks) {
    INFO(check.front() << " " << check.back());
    // strace -f: the check and every program it runs (nadine up runs each service's check).
    const auto r = run(traced(trace, check), 120s);
    INFO(r.output);
    CHECK(r.code == 0);
    CHECK(has(r.output, "valid"));
    const std::string calls = read(trace);
    CHECK(has(calls, "openat("));  // the trace really saw the program
    const std::string offending = side_effects(calls);
    INFO(offending);
    CHECK(offending.empty());
  }
  // Nothing beside the config either (the agent's check used to create <config dir>/var/).
  CHECK(tree(mesh().dir) == before);
}

TEST_CASE("nadine memory without --server reads the running store; its help names the port", "[mesh]") {
  REQUIRE(wait_for_agent_heartbeat());
  // From a folder of its own: nothing may be resolved against the current directory.
  const fs::path elsewhere = mesh().dir / "elsewhere";
  fs::create_directories(elsewhere);
  const fs::path cwd = fs::current_path();
  fs::current_path(elsewhere);
  const auto stats = run({bin("nadine"), "memory", "--config", mesh().config.string(), "stats"}, 60s);
  fs::current_path(cwd);
  INFO(stats.output);
  CHECK(stats.code == 0);
  CHECK(has(stats.output, "(the running memory-store at 127.0.0.1:50053)"));
  CHECK(fs::is_empty(elsewhere));  // no ./memory/memory.db made here
  const auto help = run({bin("nadine"), "memory", "--help"}, 20s);
  CHECK(help.code == 0);
  CHECK(has(help.output, "127.0.0.1:50053"));
  CHECK_FALSE(has(help.output, "50061"));
}

TEST_CASE("the side-effect detector sees a bind and a write", "[mesh]") {
  // The control for the check above: a program that binds a port and writes a file is caught.
  const fs::path trace = mesh().dir / "control.strace";
  const fs::path written = mesh().dir / "control.txt";
  const auto r = run(traced(trace, {"/usr/bin/python3", "-c",
                                    "import socket; s = socket.socket(); s.bind(('127.0.0.1', 0)); open('" +
                                        written.string() + "', 'w').write('x')"}),
                     60s);
  REQUIRE(r.code == 0);
  const std::string found = side_effects(read(trace));
  CHECK(has(found, "bind("));
  CHECK(has(found, written.string()));
}

TEST_CASE("a config error under nadine up stops the start with the message", "[mesh]") {
  const fs::path bad = mesh().dir / "bad.yaml";
  std::ofstream(bad) << "robot:\n  data_dir: " << (mesh().dir / "bad-data").string()
                     << "\nservices:\n  launch: [affect-engine]\naffect:\n  tick_mss: 250\n";
  // Another domain, so the lock of the running mesh is not what stops it.
  const auto r = run({bin("nadine"), "up", "--config", bad.string(), "--domain", "231"}, 60s);
  INFO(r.output);
  CHECK(r.code == 2);
  CHECK(has(r.output, "affect.tick_mss"));
  CHECK_FALSE(has(r.output, "started (pid"));
  // And the service's own check names the other section's typo too (the whole file is checked).
  const auto agent = run({bin("agent"), "--config", bad.string(), "--check-config"}, 60s);
  INFO(agent.output);
  CHECK(agent.code == 2);
  CHECK(has(agent.output, "affect.tick_mss"));
}
