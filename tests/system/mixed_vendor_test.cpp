// The demo scenario (configs/demo/scenario.yaml, --text) on a mesh split between the two DDS
// vendors: the robot config's dds.vendors puts agent, animation-engine, dashboard and memory-store
// on Cyclone DDS; affect-engine, actuator-bridge, llm-gateway, tool-hub and nadine-demo itself
// (which also publishes the visitors' user_state and utterances) stay on Fast DDS. (--text mode
// launches no vision and no asr-bridge.) Every step's expectation must hold, and each service's log
// must say it ran on the vendor it was given.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "demo_runner.h"

using namespace nadine::system_test;

namespace {

std::string read_file(const std::filesystem::path& p) {
  std::ifstream in(p);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// The vendor each service's "starting:" line names in services.log ("agent | ... DDS vendor cyclonedds, ...").
std::map<std::string, std::string> vendors_in_log(const std::string& log) {
  std::map<std::string, std::string> out;
  std::istringstream in(log);
  for (std::string line; std::getline(in, line);) {
    const auto bar = line.find(" | ");
    const auto at = line.find("DDS vendor ");
    if (bar == std::string::npos || at == std::string::npos) continue;
    const auto start = at + std::string("DDS vendor ").size();
    out[line.substr(0, bar)] = line.substr(start, line.find(',', start) - start);
  }
  return out;
}

}  // namespace

TEST_CASE("the demo scenario holds on a mesh split between Fast DDS and Cyclone DDS") {
  const std::string dir = fresh_dir("mixed-vendor");
  REQUIRE_FALSE(dir.empty());
  const std::map<std::string, std::string> split = {
      {"agent", "cyclonedds"},         {"animation-engine", "cyclonedds"}, {"dashboard", "cyclonedds"},
      {"memory-store", "cyclonedds"},  {"affect-engine", "fastdds"},       {"actuator-bridge", "fastdds"},
      {"llm-gateway", "fastdds"},      {"tool-hub", "fastdds"},
  };
  std::string config = read_file(std::string(NADINE_SOURCE_DIR) + "/configs/demo/robot.yaml");
  REQUIRE(config.find("\ndds:") == std::string::npos);  // the split below is the only dds section
  config += "\ndds:\n  vendors:\n";
  for (const auto& [service, vendor] : split) config += "    " + service + ": " + vendor + "\n";
  const std::string config_path = dir + "/robot.yaml";
  std::ofstream(config_path) << config;

  // NADINE_DDS_VENDOR would win over dds.vendors: the split must hold in a whole-suite run on
  // either vendor, so the demo and its services run without it.
  const std::string cmd = "env -u NADINE_DDS_VENDOR " + bin_dir() + "/nadine-demo --once --text --domain " + domain() +
                          " --bin-dir " + bin_dir() + " --config " + config_path + " --knowledge " +
                          NADINE_SOURCE_DIR + "/configs/knowledge --data-dir " + dir + "/data --scenario " +
                          scenario("scenario.yaml") + " 2>&1";
  std::string output;
  FILE* pipe = popen(cmd.c_str(), "r");
  REQUIRE(pipe != nullptr);
  char buf[4096];
  while (size_t n = fread(buf, 1, sizeof(buf), pipe)) output.append(buf, n);
  const int status = pclose(pipe);
  const std::string services_log = read_file(dir + "/data/services.log");
  INFO(output << "\nservices.log:\n" << services_log);
  CHECK(output.find("PASS") != std::string::npos);
  REQUIRE(WIFEXITED(status));
  REQUIRE(WEXITSTATUS(status) == 0);

  const auto ran = vendors_in_log(services_log);
  for (const auto& [service, vendor] : split) {
    INFO(service);
    REQUIRE(ran.count(service) == 1);
    CHECK(ran.at(service) == vendor);
  }
  std::filesystem::remove_all(dir);
}
