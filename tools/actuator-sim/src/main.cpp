// actuator-sim: the swap-in robot. Opens one pseudo-terminal per controller of the rig, links each
// controller's `port` path to it, speaks Maestro / DYNAMIXEL 2.0 / Nadine framed protocol, moves
// simulated servos and records their trajectory.
#include <cstdio>
#include <cstdlib>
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

void usage() {
  std::cout << "usage: actuator-sim [--rig FILE] [--link-dir DIR] [--paths-file FILE] [--record FILE.csv|FILE.jsonl]\n"
               "                    [--rate HZ] [--tau-ms MS] [--servo-rate UNITS_PER_S] [--duration S]\n"
               "  --rig         rig joint map (default configs/robots/nadine_joints.yaml, or under $NADINE_SOURCE_DIR)\n"
               "  --link-dir    put the port links in DIR/<controller> instead of each controller's `port`\n"
               "  --paths-file  write '<controller> <pty slave> <link>' lines there once the ports are up\n"
               "  --record      trajectory: t,controller,joint,device_target,output,position,flags\n"
               "  --rate        servo integration and recording rate, default 200 Hz\n"
               "  --tau-ms      servo time constant, default 40 ms\n"
               "  --servo-rate  servo top speed in normalised units/s, default 12\n"
               "  --duration    stop after S seconds (default: run until SIGINT/SIGTERM)\n"
               "  --publish-hz  DDS sim/actuator_state rate, default 25, 0 = off (builds with DDS only)\n"
               "  --domain      DDS domain (default NADINE_DOMAIN or 0)\n";
}

std::string default_rig() {
  const std::string local = "configs/robots/nadine_joints.yaml";
  if (std::ifstream(local)) return local;
  if (const char* src = std::getenv("NADINE_SOURCE_DIR")) return std::string(src) + "/" + local;
  return local;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace nadine;
  log::init("actuator-sim");
  std::string rig_file = default_rig();
  std::string link_dir;
  std::string paths_file;
  double duration_s = 0;
  double publish_hz = 25;
  int domain = 0;
  actuator_sim::SimulatorConfig config;
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string arg = argv[i];
      auto value = [&]() -> std::string {
        if (i + 1 >= argc) throw std::invalid_argument(arg + " needs a value");
        return argv[++i];
      };
      if (arg == "--rig") rig_file = value();
      else if (arg == "--link-dir") link_dir = value();
      else if (arg == "--paths-file") paths_file = value();
      else if (arg == "--record") config.record_path = value();
      else if (arg == "--rate") config.rate_hz = std::stod(value());
      else if (arg == "--tau-ms") config.servo.tau_s = std::stod(value()) / 1000.0;
      else if (arg == "--servo-rate") config.servo.max_rate = std::stod(value());
      else if (arg == "--duration") duration_s = std::stod(value());
      else if (arg == "--publish-hz") publish_hz = std::stod(value());
      else if (arg == "--domain") domain = std::stoi(value());
      // `nadine up` hands every child the robot config; the simulator needs only its rig.
      else if (arg == "--config") (void)value();
      else if (arg == "-h" || arg == "--help") {
        usage();
        return 0;
      } else {
        throw std::invalid_argument("unknown option " + arg);
      }
    }
    if (!(config.servo.tau_s > 0) || !(config.servo.max_rate > 0)) throw std::invalid_argument("--tau-ms and --servo-rate must be > 0");
  } catch (const std::exception& e) {
    std::cerr << "actuator-sim: " << e.what() << "\n";
    usage();
    return 2;
  }

  servo::RigConfig rig;
  try {
    rig = servo::load_rig_file(rig_file);
  } catch (const ConfigError& e) {
    std::cerr << "actuator-sim: " << e.what() << "\n";
    return 2;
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
