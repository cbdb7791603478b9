// nadine — the one CLI of the robot. Built-in (parsed here with CLI11): up, status, chat, say,
// bench, help. Everything else `nadine X ...` runs the program `nadine-X ...` beside it (spy,
// memory, llm, tools, affect, security, demo, check-config), which parses its own arguments, and
// `nadine bench NAME ...` runs `nadine-bench-NAME ...`.
// Exit codes: 0 done, 1 the command failed, 2 a bad argument, value or config (the message says which).
#include <limits.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <set>
#include <string>
#include <vector>

#include "nadine/common/user_id.h"
#include "nadine/cli/commands.h"
#include "nadine/common/config.h"
#include "nadine/common/log.h"

namespace {

namespace fs = std::filesystem;

fs::path self_dir() {
  char path[PATH_MAX] = {0};
  const ssize_t n = readlink("/proc/self/exe", path, sizeof(path) - 1);
  if (n <= 0) return ".";
  return fs::path(std::string(path, static_cast<std::size_t>(n))).parent_path();
}

// execv of bin/<program> with `args` after it; returns only on failure.
int run_program(const std::string& program, const std::vector<std::string>& args) {
  const fs::path exe = self_dir() / program;
  if (!fs::exists(exe)) {
    std::fprintf(stderr, "nadine: '%s' is not built (no %s). Try: nadine help\n", program.c_str(), exe.c_str());
    return 127;
  }
  std::vector<std::string> all = {exe.string()};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  execv(argv[0], argv.data());
  std::fprintf(stderr, "nadine: cannot run %s: %s\n", argv[0], std::strerror(errno));
  return 127;
}

// The programs `nadine X` runs, with what they do (for the help); each parses its own arguments.
const std::vector<std::pair<std::string, std::string>>& programs() {
  static const std::vector<std::pair<std::string, std::string>> all = {
      {"demo", "[--text]  the whole robot offline, with the scripted scenario"},
      {"spy", "list|echo T|hz T|record F|replay F  watch the mesh through Cyclone DDS"},
      {"memory", "ingest|search|list|export|forget|stats ...  the memory store (the running one by default)"},
      {"llm", "chat TEXT  stream a reply from the LLM gateway"},
      {"tools", "list | call NAME JSON  the tool hub"},
      {"security", "init DIR | add NAME ... | check DIR | grants  the keystore (DDS Security, gRPC TLS)"},
      {"affect", "simulate SCRIPT.yaml [--plot FILE.png]"},
      {"check-config", "[--config FILE]  the whole config, every section, through every service's reader"},
  };
  return all;
}

const char* kBenchmarks =
    "dds, affect, llm, agent, locomo, memory-scale, vision, asr, animation, actuators, e2e; `locomo --qa`: whole\n"
    "answers (memory + agent + LLM gateway) scored with LoCoMo's F1";

std::string program_help() {
  std::string text = "\nCommands run as programs of their own (`nadine X --help` for each):\n";
  for (const auto& [name, what] : programs()) text += "  " + name + " " + what + "\n";
  text += "\nWith NADINE_KEYSTORE=DIR every participant and gRPC call is secured; a tool runs as\n"
          "NADINE_IDENTITY (default: its own name, e.g. nadine-chat). Exit codes: 0 done, 1 failed,\n"
          "2 a bad argument, value or config.";
  return text;
}

void add_common(CLI::App* app, nadine::cli::CommonOptions& common) {
  app->add_option("--config", common.config_path, "the robot config (default: $NADINE_CONFIG, else configs/default.yaml)")
      ->type_name("FILE");
  app->add_option("--domain", common.domain, "DDS domain id (default: $NADINE_DOMAIN, else robot.domain)")
      ->type_name("N")
      ->check(CLI::Range(0, 232));
}

// User ids are bounded by the IDL (string<64>, nadine/common/user_id.h).
constexpr std::size_t kMaxUserId = nadine::kMaxUserIdBytes;

CLI::Option* add_user(CLI::App* app, std::string& user) {
  return app->add_option("--user", user, "the user id the robot knows you by")
      ->type_name("ID")
      ->capture_default_str()
      ->check(
          [](const std::string& id) -> std::string {
            if (id.empty()) return "a user id is not empty";
            if (id.size() > kMaxUserId) return "user ids are at most " + std::to_string(kMaxUserId) + " bytes";
            return {};
          },
          "at most 64 bytes");
}

}  // namespace

int main(int argc, char** argv) {
  using namespace nadine::cli;
  // `nadine X ...` for a program of its own: everything after X is that program's to parse.
  if (argc >= 2 && argv[1][0] != '-') {
    const std::string command = argv[1];
    for (const auto& [name, what] : programs()) {
      if (name == command) return run_program("nadine-" + name, std::vector<std::string>(argv + 2, argv + argc));
    }
  }

  CLI::App app("nadine: the one CLI of the Nadine robot", "nadine");
  app.require_subcommand(0, 1);

  UpOptions up;
  CLI::App* up_cmd = app.add_subcommand("up", "launch and supervise the services the config names (services.launch), "
                                              "then load the knowledge base (services.knowledge)");
  add_common(up_cmd, up.common);
  up_cmd->add_option("--only", up.only, "launch only these services (comma-separated names)")->type_name("A,B");
  up_cmd->add_option("--keystore", up.keystore, "DDS Security + gRPC TLS for every service (as NADINE_KEYSTORE)")
      ->type_name("DIR");
  auto* knowledge = up_cmd->add_option("--knowledge", up.knowledge, "the knowledge base to load (a folder or a file)")
                        ->type_name("PATH");
  up_cmd->add_flag("--no-knowledge", up.no_knowledge, "load no knowledge base")->excludes(knowledge);
  up_cmd->add_flag("--check-config", up.check_config,
                   "check the whole config and every launched service's arguments, start nothing; exit 0 or 2");

  StatusOptions status;
  CLI::App* status_cmd = app.add_subcommand("status", "which services are alive (from their heartbeats)");
  add_common(status_cmd, status.common);
  status_cmd->add_option("--wait-ms", status.wait_ms, "listen at least this long")
      ->capture_default_str()
      ->check(CLI::Range(0, 600000));
  status_cmd->add_flag("--verbose", status.verbose, "the discovery timeline on stderr");

  ChatOptions chat;
  CLI::App* chat_cmd = app.add_subcommand("chat", "talk to the robot from the terminal (a line each; Ctrl-D ends)");
  add_common(chat_cmd, chat.common);
  add_user(chat_cmd, chat.user);
  chat_cmd->add_option("--name", chat.name, "your name, told to the robot with your presence")->type_name("NAME");

  SayOptions say;
  CLI::App* say_cmd = app.add_subcommand("say", "one utterance, for scripts: prints the answer, exit 0 once it is complete");
  add_common(say_cmd, say.common);
  add_user(say_cmd, say.user);
  say_cmd->add_option("--wait-ms", say.wait_ms, "give up on the answer after this long")
      ->capture_default_str()
      ->check(CLI::Range(1, 600000));
  say_cmd->add_option("TEXT", say.words, "what to say (the words are joined with spaces)")->required();

  std::string bench_name;
  std::vector<std::string> bench_args;
  CLI::App* bench_cmd =
      app.add_subcommand("bench", std::string("run a benchmark program: nadine-bench-NAME [ARGS]. NAME: ") + kBenchmarks);
  bench_cmd->add_option("NAME", bench_name, "the benchmark")->required();
  // Everything after NAME (its --help included) belongs to the benchmark program.
  bench_cmd->prefix_command();

  CLI::App* help_cmd = app.add_subcommand("help", "this help");
  app.footer(program_help());  // after the subcommands: theirs stay their own

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  if (app.get_subcommands().empty() || help_cmd->parsed()) {
    // The formatter, not app.help(): that one shows the selected subcommand's, `help` itself.
    std::cout << app.get_formatter()->make_help(&app, "nadine", CLI::AppFormatMode::Normal);
    return 0;
  }
  try {
    nadine::log::init("nadine", "warn");
    if (up_cmd->parsed()) return command_up(up, self_dir());
    if (status_cmd->parsed()) return command_status(status);
    if (chat_cmd->parsed()) return command_chat(chat);
    if (say_cmd->parsed()) return command_say(say);
    if (bench_cmd->parsed()) {
      bench_args = bench_cmd->remaining();
      // `bench locomo --qa`: the whole-answer benchmark (memory and brain), its own program.
      if (bench_name == "locomo") {
        std::vector<std::string> rest;
        bool qa = false;
        for (const auto& a : bench_args) {
          if (a == "--qa") qa = true;
          else rest.push_back(a);
        }
        if (qa) return run_program("nadine-bench-locomo-qa", rest);
      }
      return run_program("nadine-bench-" + bench_name, bench_args);
    }
  } catch (const nadine::ConfigError& e) {
    std::fprintf(stderr, "nadine: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "nadine: %s\n", e.what());
    return 1;
  }
  return 0;
}
