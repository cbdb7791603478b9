// Issue 19: every command parses its arguments the same way (CLI11). --help and -h print usage and
// do nothing else; an unknown flag or a bad value is an error with exit 2 and a message naming it.
// Runs the built programs as children, in this test's own network namespace (a `nadine up --help`
// that started a mesh, as it did, stays in here and times out instead of exiting 0).
#include <catch2/catch.hpp>

#include "cli_process.h"

using nadine::cli_test::bin;
using nadine::cli_test::run;

namespace {

bool has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

}  // namespace

TEST_CASE("--help and -h on every built-in command print usage and start nothing") {
  const std::vector<std::vector<std::string>> commands = {
      {"--help"},          {"-h"},           {"help"},           {"up", "--help"},    {"up", "-h"},
      {"status", "--help"}, {"chat", "--help"}, {"say", "--help"}, {"say", "-h"},    {"bench", "--help"},
  };
  for (const auto& args : commands) {
    std::vector<std::string> argv = {bin("nadine")};
    argv.insert(argv.end(), args.begin(), args.end());
    INFO(args.front() << (args.size() > 1 ? " " + args[1] : ""));
    const auto r = run(argv, std::chrono::seconds(20));
    INFO(r.output);
    CHECK(r.code == 0);
    CHECK((has(r.output, "Usage") || has(r.output, "usage")));
    CHECK_FALSE(has(r.output, "started (pid"));
  }
  // The benchmarks are named in bench's help instead of "'nadine-bench---help' is not built".
  CHECK(has(run({bin("nadine"), "bench", "--help"}).output, "locomo"));
  // chat --help does not wait on stdin for lines to send.
  CHECK(has(run({bin("nadine"), "chat", "--help"}).output, "--name"));
}

TEST_CASE("tools/nadine help prints help, not the script") {
  const auto r = run({std::string(NADINE_SOURCE_DIR) + "/tools/nadine", "help"}, std::chrono::seconds(20),
                     {"NADINE_BUILD_DIR=" + std::string(NADINE_BINARY_DIR)});
  INFO(r.output);
  CHECK(r.code == 0);
  CHECK(has(r.output, "usage: tools/nadine COMMAND"));
  CHECK(has(r.output, "nadine: the one CLI"));
  CHECK_FALSE(has(r.output, "set -euo pipefail"));
}

TEST_CASE("bad domain values are errors with exit 2 and a clear message") {
  for (const std::string value : {"abc", "300", "-1", "7x", ""}) {
    INFO("--domain '" << value << "'");
    const auto r = run({bin("nadine"), "status", "--domain", value}, std::chrono::seconds(20));
    INFO(r.output);
    CHECK(r.code == 2);
    CHECK(has(r.output, "--domain"));
    CHECK_FALSE(has(r.output, "stoi"));
  }
  for (const std::string value : {"abc", "300", "-1"}) {
    INFO("NADINE_DOMAIN=" << value);
    const auto r = run({bin("nadine"), "status"}, std::chrono::seconds(20), {"NADINE_DOMAIN=" + value});
    INFO(r.output);
    CHECK(r.code == 2);
    CHECK(has(r.output, "NADINE_DOMAIN='" + value + "'"));
  }
}

TEST_CASE("unknown flags, missing values and bad values are errors with exit 2") {
  const std::vector<std::vector<std::string>> commands = {
      {"status", "--bogus"},
      {"status", "--wait-ms", "soon"},
      {"up", "--bogus"},
      {"up", "--only"},
      {"say"},
      {"say", "hello", "--user", std::string(65, 'u')},  // user ids are at most 64 bytes
      {"chat", "--nmae", "Mei"},
      {"no-such-command"},
      {"bench"},
  };
  for (const auto& args : commands) {
    std::vector<std::string> argv = {bin("nadine")};
    argv.insert(argv.end(), args.begin(), args.end());
    INFO(args.front() << (args.size() > 1 ? " " + args[1] : ""));
    const auto r = run(argv, std::chrono::seconds(20));
    INFO(r.output);
    CHECK(r.code == 2);
    CHECK(r.output.size() > 10);  // says why
  }
}

TEST_CASE("every service parses the same way: --help, unknown flags, bad values") {
  for (const std::string service : {"agent", "affect-engine", "memory-store", "dashboard", "llm-gateway", "tool-hub",
                                    "actuator-bridge", "sensor-gateway", "vision", "animation-engine", "asr-bridge"}) {
    INFO(service);
    const auto help = run({bin(service), "--help"}, std::chrono::seconds(20));
    INFO(help.output);
    CHECK(help.code == 0);
    CHECK(has(help.output, "--check-config"));
    const auto unknown = run({bin(service), "--bogus"}, std::chrono::seconds(20));
    INFO(unknown.output);
    CHECK(unknown.code == 2);
    CHECK(has(unknown.output, "--bogus"));
    const auto domain = run({bin(service), "--domain", "abc"}, std::chrono::seconds(20));
    INFO(domain.output);
    CHECK(domain.code == 2);
    const auto env_domain = run({bin(service), "--check-config"}, std::chrono::seconds(20), {"NADINE_DOMAIN=abc"});
    INFO(env_domain.output);
    CHECK(env_domain.code == 2);
    CHECK(has(env_domain.output, "NADINE_DOMAIN"));
  }
  // The two that serve gRPC take --listen, with a value.
  CHECK(has(run({bin("tool-hub"), "--help"}).output, "--listen"));
  CHECK(run({bin("llm-gateway"), "--listen"}).code == 2);
}

TEST_CASE("the programs behind nadine X: --help prints usage, bad values exit 2") {
  const std::vector<std::vector<std::string>> helps = {
      {"security", "--help"}, {"security", "init", "--help"}, {"memory", "--help"}, {"llm", "--help"},
      {"llm", "chat", "--help"}, {"tools", "--help"},          {"affect", "--help"}, {"bench", "dds", "--help"},
      {"bench", "agent", "--help"}, {"check-config", "--help"}, {"demo", "--help"},
  };
  for (const auto& args : helps) {
    std::vector<std::string> argv = {bin("nadine")};
    argv.insert(argv.end(), args.begin(), args.end());
    INFO(args[0] << " " << args[1]);
    const auto r = run(argv, std::chrono::seconds(20));
    INFO(r.output);
    CHECK(r.code == 0);
    CHECK((has(r.output, "Usage") || has(r.output, "usage")));
  }
  const std::vector<std::vector<std::string>> bad = {
      {"security", "init", "/nonexistent-nadine-keystore", "--days", "abc"},
      {"llm", "chat", "hi", "--timeout-ms", "soon"},
      {"bench", "agent", "--turns", "many"},
      {"bench", "dds", "--domain", "300"},
      {"demo", "--domain", "abc"},
      {"memory", "--bogus", "stats"},
  };
  for (const auto& args : bad) {
    std::vector<std::string> argv = {bin("nadine")};
    argv.insert(argv.end(), args.begin(), args.end());
    INFO(args[0] << " " << args[1]);
    const auto r = run(argv, std::chrono::seconds(20));
    INFO(r.output);
    CHECK(r.code == 2);
    CHECK_FALSE(has(r.output, "stoi"));
  }
  const auto sim_help = run({bin("actuator-sim"), "--help"});
  CHECK(sim_help.code == 0);
  CHECK(has(sim_help.output, "--check-config"));
  CHECK(run({bin("actuator-sim"), "--domain", "abc"}).code == 2);
  CHECK(run({bin("actuator-sim"), "--check-config"}).code == 0);
}

TEST_CASE("nadine tools call with arguments that are not JSON answers bad_arguments") {
  // In this process (--direct), with the tools offline as on the embedded defaults: the request is
  // refused for what it is, not answered "offline".
  const auto r = run({bin("nadine"), "tools", "call", "weather", "{bad json", "--direct"}, std::chrono::seconds(20));
  INFO(r.output);
  CHECK(has(r.output, "bad_arguments"));
  CHECK_FALSE(has(r.output, "offline"));
}

TEST_CASE("nadine up --check-config checks the shipped config for every launched service and starts nothing") {
  const auto r = run({bin("nadine"), "up", "--check-config"}, std::chrono::seconds(120));
  INFO(r.output);
  CHECK(r.code == 0);
  CHECK(has(r.output, "is valid for all 12 services; nothing started"));
  CHECK_FALSE(has(r.output, "started (pid"));
}
