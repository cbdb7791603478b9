#pragma once
// What every service executable shares: argument parsing, the robot config, logging, the one
// DDS participant, the lifecycle state and the 2 Hz heartbeat on system/heartbeat.
//
//   int main(int argc, char** argv) {
//     return nadine::dds::run_service(argc, argv, "affect-engine", [](nadine::dds::ServiceContext& ctx) {
//       AffectConfig config = read_affect_config(ctx.config.child("affect"));   // configure
//       AffectAdapter adapter(ctx.participant(), config);
//       ctx.activate();                                                          // heartbeat says active
//       ctx.spin([&] { adapter.tick(); }, std::chrono::milliseconds(500));       // until SIGINT/SIGTERM
//       return 0;
//     });
//   }
#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include "nadine/common/config.h"
#include "nadine/common/lifecycle.h"
#include "nadine/common/robot_config.h"
#include "nadine/dds/endpoint.h"

namespace nadine::dds {

struct ServiceArgs {
  std::string config_path;       // --config FILE
  std::optional<int> domain;     // --domain N
  std::string log_level;         // --log-level LEVEL
  bool check_config = false;     // --check-config: read and validate the config, then exit 0
  std::vector<std::string> rest; // everything else, for the service
};

// Parses --config, --domain, --log-level and --help; the rest is left for the service.
ServiceArgs parse_service_args(int argc, char** argv);

class Heartbeat {
 public:
  Heartbeat(std::shared_ptr<Participant> participant, std::string service);
  ~Heartbeat();  // publishes a last "finalized" beat and disposes the instance
  void set_state(LifecycleState state);
  LifecycleState state() const { return state_.load(); }

 private:
  void beat();
  std::shared_ptr<Participant> participant_;
  std::string service_;
  std::unique_ptr<Publisher<nadine::Heartbeat>> publisher_;
  std::atomic<LifecycleState> state_{LifecycleState::kUnconfigured};
  std::int64_t started_unix_ns_ = 0;
  std::atomic<bool> running_{true};
  std::thread thread_;
};

class ServiceContext {
 public:
  ServiceContext(std::string service, ServiceArgs args, ConfigNode config, RobotConfig robot, std::string config_path,
                 std::shared_ptr<Participant> participant);
  const std::string& service() const { return service_; }
  const ServiceArgs& args() const { return args_; }
  ConfigNode& config() { return config_; }
  const RobotConfig& robot() const { return robot_; }
  const std::string& config_path() const { return config_path_; }
  // The robot's data directory, absolute and created.
  std::string data_dir() const;
  std::shared_ptr<Participant> participant() { return participant_; }

  // The service is configured and starts working. With --check-config the config has been read in
  // full by now, so the service exits here with status 0.
  void activate();
  void deactivate() { heartbeat_.set_state(LifecycleState::kInactive); }
  void set_state(LifecycleState state) { heartbeat_.set_state(state); }
  // Calls `tick` every `period` until SIGINT/SIGTERM (or request_stop()).
  void spin(const std::function<void()>& tick = {}, std::chrono::milliseconds period = std::chrono::milliseconds(100));

 private:
  std::string service_;
  ServiceArgs args_;
  ConfigNode config_;
  RobotConfig robot_;
  std::string config_path_;
  std::shared_ptr<Participant> participant_;
  Heartbeat heartbeat_;
};

// The whole main(): args, config (a ConfigError exits 2 with file:line: key: message), logging,
// participant, heartbeat; then `body` configures and runs the service. Exceptions from body are
// logged and exit 1.
int run_service(int argc, char** argv, const std::string& service, const std::function<int(ServiceContext&)>& body);

}  // namespace nadine::dds
