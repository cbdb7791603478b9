// The whole-file check (nadine-check-config, run by every service's --check-config and by
// `nadine up`): each section is read by its owner's reader, so a typo in one section is found
// whichever service asks, and every failing section is named.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "nadine/cli/config_check.h"

namespace fs = std::filesystem;

namespace {

fs::path write_config(const std::string& name, const std::string& text) {
  const fs::path dir = fs::temp_directory_path() / ("nadine-config-check-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path file = dir / name;
  std::ofstream(file) << text;
  return file;
}

bool mentions(const std::vector<std::string>& errors, const std::string& text) {
  for (const auto& e : errors) {
    if (e.find(text) != std::string::npos) return true;
  }
  return false;
}

}  // namespace

TEST_CASE("the shipped default config passes the whole-file check") {
  const auto result = nadine::cli::check_robot_config(std::string(NADINE_SOURCE_DIR) + "/configs/default.yaml");
  INFO((result.errors.empty() ? std::string() : result.errors.front()));
  CHECK(result.ok());
  CHECK(result.checked.size() >= 14);
}

TEST_CASE("a typo in one service's section fails the check, naming the key") {
  const fs::path file = write_config("typo.yaml", "robot:\n  name: Nadine\naffect:\n  tick_mss: 250\n");
  const auto result = nadine::cli::check_robot_config(file.string());
  REQUIRE(result.errors.size() == 1);
  CHECK(result.errors[0].find("affect.tick_mss") != std::string::npos);
}

TEST_CASE("every failing section is reported, not only the first") {
  const fs::path file = write_config("two.yaml",
                                     "agent:\n  no_such_key: 1\nservices:\n  launch:\n    - {name: agent, restrat: false}\n"
                                     "dashboard:\n  listen: nowhere\n");
  const auto result = nadine::cli::check_robot_config(file.string());
  CHECK(mentions(result.errors, "agent.no_such_key"));
  CHECK(mentions(result.errors, "restrat"));
  CHECK(mentions(result.errors, "dashboard.listen"));
}

TEST_CASE("an unknown top-level section and a bad robot value are errors") {
  CHECK(mentions(nadine::cli::check_robot_config(write_config("section.yaml", "afect:\n  tick_ms: 250\n").string()).errors,
                 "afect"));
  CHECK(mentions(nadine::cli::check_robot_config(write_config("domain.yaml", "robot:\n  domain: 300\n").string()).errors,
                 "robot.domain"));
}
