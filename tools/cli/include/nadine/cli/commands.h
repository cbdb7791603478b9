#pragma once
// The built-in commands of the `nadine` CLI. Each takes argv with its own name first.
#include <filesystem>

namespace nadine::cli {

int command_up(int argc, char** argv, const std::filesystem::path& bin_dir);
int command_status(int argc, char** argv);
int command_chat(int argc, char** argv);
int command_say(int argc, char** argv);

}  // namespace nadine::cli
