// actuator-sim: the swap-in robot. Opens one pseudo-terminal per controller of the rig, links each
// controller's `port` path to it, speaks Maestro / DYNAMIXEL 2.0 / Nadine framed protocol, moves
// simulated servos and records their trajectory.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "nadine/actuator_sim/actuator_simulator.h"
#include "nadine/common/config.h"
#include "nadine/common/lifecycle.h"
#include "nadine/common/log.h"
#ifdef NADINE_SIM_WITH_DDS
#include "sim_state_publisher.h"
#endif

namespace {

const char* const kDefaultRig = "configs/robots/nadine_joints.yaml";

// A relative rig path, looked up as actuator-bridge looks up its rig_file: in the current folder,
// beside the repository of the robot config (`nadine up` passes --config), under $NADINE_SOURCE_DIR,
// then in the source tree this program was built from. Else it stays as given (and fails to open).
std::string resolve_rig(const std::string& rig, const std::string& robot_config) {
  namespace fs = std::filesystem;
  if (fs::path(rig).is_absolute() || fs::exists(rig)) return rig;
  std::vector<fs::path> candidates;
  if (!robot_config.empty()) {
    const fs::path config_dir = fs::absolute(robot_config).parent_path();
    candidates.push_back(config_dir.parent_path() / rig);  // <repo>/configs/default.yaml
    candidates.push_back(config_dir / rig);
  }
  if (const char* src = std::getenv("NADINE_SOURCE_DIR"); src && *src) candidates.push_back(fs::path(src) / rig);
#ifdef NADINE_SOURCE_DIR
  candidates.push_back(fs::path(NADINE_SOURCE_DIR) / rig);
#endif
  for (const fs::path& p : candidates) {
    if (fs::exists(p)) return p.string();
  }
  return rig;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace nadine;
  log::init("actuator-sim");
  std::string rig_file = kDefaultRig;
  std::string link_dir;
  std::string paths_file;
  double duration_s = 0;
  double publish_hz = 25;
  int domain = 0;
  actuator_sim::SimulatorConfig config;
  bool check_config = false;
  std::string robot_config;  // `nadine up` hands every child the robot config; the simulator needs only its rig
  CLI::App app("actuator-sim: the swap-in robot; one pseudo-terminal per controller of the rig, linked at each "
               "controller's `port`, speaking Maestro / DYNAMIXEL 2.0 / Nadine framed protocol",
               "actuator-sim");
  app.add_option("--rig", rig_file, "rig joint map (default configs/robots/nadine_joints.yaml, or under $NADINE_SOURCE_DIR)")
      ->capture_default_str();
  app.add_option("--link-dir", link_dir, "put the port links in DIR/<controller> instead of each controller's `port`");
  app.add_option("--paths-file", paths_file, "write '<controller> <pty slave> <link>' lines there once the ports are up");
  app.add_option("--record", config.record_path, "trajectory (.csv or .jsonl): t,controller,joint,device_target,output,position,flags");
  app.add_option("--rate", config.rate_hz, "servo integration and recording rate, Hz")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 100000.0));
  double tau_ms = config.servo.tau_s * 1000.0;
  app.add_option("--tau-ms", tau_ms, "servo time constant, ms")->capture_default_str()->check(CLI::Range(0.001, 60000.0));
  app.add_option("--servo-rate", config.servo.max_rate, "servo top speed in normalised units/s")
      ->capture_default_str()
      ->check(CLI::Range(0.001, 1e6));
  app.add_option("--duration", duration_s, "stop after S seconds (0: run until SIGINT/SIGTERM)")->check(CLI::Range(0.0, 1e9));
  app.add_option("--publish-hz", publish_hz, "DDS sim/actuator_state rate, 0 = off (builds with DDS only)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 10000.0));
  app.add_option("--domain", domain, "DDS domain (default NADINE_DOMAIN or 0)")->check(CLI::Range(0, 232));
  app.add_option("--config", robot_config, "the robot config (ignored: the rig is --rig)")->type_name("FILE");
  app.add_flag("--check-config", check_config, "read the rig file and exit 0 (valid) or 2; opens no terminal");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  config.servo.tau_s = tau_ms / 1000.0;
  rig_file = resolve_rig(rig_file, robot_config);

  servo::RigConfig rig;
  try {
    rig = servo::load_rig_file(rig_file);
  } catch (const ConfigError& e) {
    std::cerr << "actuator-sim: " << e.what() << "\n";
    return 2;
  }
  if (check_config) {
    std::cout << "actuator-sim: rig " << rig_file << " is valid\n";
    return 0;
  }
  if (!link_dir.empty()) {
    for (auto& c : rig.controllers) c.port = link_dir + "/" + c.name;
  }
  auto sim = actuator_sim::ActuatorSimulator::create(rig, config, SystemClock::instance());
  if (!sim.ok()) {
    std::cerr << "actuator-sim: " << sim.error().describe() << "\n";
    return 1;
  }
  const auto slaves = (*sim)->slave_paths();
  std::string listing;
  for (std::size_t i = 0; i < slaves.size(); ++i) {
    listing += rig.controllers[i].name + " " + slaves[i] + " " + rig.controllers[i].port + "\n";
    log::info("controller {} ({}) on {} linked at {}", rig.controllers[i].name,
              servo::to_string(rig.controllers[i].protocol), slaves[i], rig.controllers[i].port);
  }
  std::cout << listing << std::flush;
  if (!paths_file.empty()) {
    // Written last and whole, so a script waiting for the file sees every port ready.
    const std::string tmp = paths_file + ".tmp";
    std::ofstream(tmp) << listing;
    std::rename(tmp.c_str(), paths_file.c_str());
  }

#ifdef NADINE_SIM_WITH_DDS
  std::unique_ptr<actuator_sim::SimStatePublisher> publisher;
  if (publish_hz > 0) {
    // A keystore the DDS plugins refuse, or a profile security cannot cover, is a config error.
    Result<std::unique_ptr<actuator_sim::SimStatePublisher>> created = make_error(ErrorCode::kUnavailable, "no DDS");
    try {
      created = actuator_sim::SimStatePublisher::create(domain);
    } catch (const ConfigError& e) {
      std::cerr << "actuator-sim: " << e.what() << "\n";
      return 2;
    }
    if (!created) {
      std::cerr << "actuator-sim: DDS: " << created.error().describe() << "\n";
      return 1;
    }
    publisher = std::move(*created);
  }
#else
  if (publish_hz > 0) log::debug("built without DDS: joint state is not published ({} {})", publish_hz, domain);
#endif

  install_stop_handlers();
  [[maybe_unused]] Nanos next_publish = SystemClock::instance().now();
  const Nanos start = SystemClock::instance().now();
  const Nanos step = static_cast<Nanos>(1e9 / config.rate_hz);
  Nanos next_report = start + 10 * kNanosPerSecond;
  while (!stop_requested()) {
    const Nanos now = SystemClock::instance().now();
    if (duration_s > 0 && now - start >= static_cast<Nanos>(duration_s * 1e9)) break;
    (*sim)->poll(static_cast<int>(std::max<Nanos>(1, step / kNanosPerMilli)));
    (*sim)->advance();
#ifdef NADINE_SIM_WITH_DDS
    if (publisher && now >= next_publish) {
      (void)publisher->publish(**sim);
      next_publish = now + static_cast<Nanos>(1e9 / publish_hz);
    }
#endif
    if (now >= next_report) {
      log::info("received {} bytes, {} rejected packets, {} out-of-range commands, {} bus collisions",
                (*sim)->bytes_received(), (*sim)->rejected_packets(), (*sim)->violations(), (*sim)->collisions());
      next_report = now + 10 * kNanosPerSecond;
    }
  }
  (*sim)->flush();
  log::info("stopped: {} bytes, {} rejected packets, {} out-of-range commands, {} bus collisions, {} samples",
            (*sim)->bytes_received(), (*sim)->rejected_packets(), (*sim)->violations(), (*sim)->collisions(),
            (*sim)->samples_recorded());
  return 0;
}
