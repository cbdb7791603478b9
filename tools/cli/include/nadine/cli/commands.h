#pragma once
// The built-in commands of the `nadine` CLI, each with its options already parsed (main.cpp, CLI11).
// A ConfigError thrown from a command is a bad config or value: exit 2 with the message.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace nadine::cli {

struct CommonOptions {
  std::string config_path;    // --config FILE ("" = $NADINE_CONFIG, else configs/default.yaml)
  std::optional<int> domain;  // --domain N, in [0, 232] ($NADINE_DOMAIN, else robot.domain)
};

struct UpOptions {
  CommonOptions common;
  std::string only;       // --only a,b: launch just these
  std::string keystore;   // --keystore DIR
  std::string knowledge;  // --knowledge PATH
  bool no_knowledge = false;
  bool check_config = false;  // --check-config: check the file and every launched service, start nothing
};

struct StatusOptions {
  CommonOptions common;
  int wait_ms = 1500;
  bool verbose = false;
};

struct ChatOptions {
  CommonOptions common;
  std::string user = "u-guest";
  std::string name;
};

struct SayOptions {
  CommonOptions common;
  std::string user = "u-guest";
  std::vector<std::string> words;
  int wait_ms = 15000;
};

int command_up(const UpOptions& options, const std::filesystem::path& bin_dir);
int command_status(const StatusOptions& options);
int command_chat(const ChatOptions& options);
int command_say(const SayOptions& options);

// Colour on this stream: a terminal, and NO_COLOR (https://no-color.org) unset or empty.
bool use_color(int fd);

}  // namespace nadine::cli
