#pragma once
// What every service executable shares: argument parsing, the robot config, logging, the one
// DDS participant, the lifecycle state and the 2 Hz heartbeat on system/heartbeat.
//
//   int main(int argc, char** argv) {
//     return nadine::dds::run_service(argc, argv, "affect-engine", [](nadine::dds::ServiceContext& ctx) {
//       AffectConfig config = read_affect_config(ctx.config.child("affect"));   // configure
//       ctx.config_read();                         // --check-config ends here: nothing opened yet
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

namespace CLI {
class App;
}

namespace nadine::dds {

struct ServiceArgs {
  std::string config_path;       // --config FILE
  std::optional<int> domain;     // --domain N, in [0, 232]
  std::string log_level;         // --log-level LEVEL
  bool check_config = false;     // --check-config: read and validate the config, then exit 0 or 2
};

// A service's own flags (e.g. --listen), added to the one parser every service shares.
using ExtraOptions = std::function<void(CLI::App&)>;

// Parses --config, --domain, --log-level, --check-config and the service's own flags with CLI11.
// nullopt when the process should end with `exit_code`: 0 after --help/-h printed the usage, 2
// after an unknown flag or a bad value was named on stderr.
std::optional<ServiceArgs> parse_service_args(int argc, char** argv, const std::string& service, int& exit_code,
                                              const ExtraOptions& extra = {});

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
  // The robot's data directory, absolute and created. Under --check-config it ends the check
  // (creating it would be a write), as config_read() does.
  std::string data_dir() const;
  // The participant. Under --check-config there is none (a check binds no port): asking for it
  // ends the check, as config_read() does.
  std::shared_ptr<Participant> participant();

  // The service has read its whole section and nothing is opened, bound or written yet. With
  // --check-config the process ends here: the rest of the file is checked (nadine-check-config)
  // and it exits 0 or 2. Call it before the first socket, device, file or participant.
  void config_read();
  // The service is configured and starts working (a service that did not call config_read()
  // ends its check here too).
  void activate();
  void deactivate() { set_state(LifecycleState::kInactive); }
  void set_state(LifecycleState state) {
    if (heartbeat_) heartbeat_->set_state(state);
  }
  // Calls `tick` every `period` until SIGINT/SIGTERM (or request_stop()).
  void spin(const std::function<void()>& tick = {}, std::chrono::milliseconds period = std::chrono::milliseconds(100));

 private:
  std::string service_;
  ServiceArgs args_;
  ConfigNode config_;
  RobotConfig robot_;
  std::string config_path_;
  std::shared_ptr<Participant> participant_;
  std::unique_ptr<Heartbeat> heartbeat_;  // none under --check-config
};

// The whole main(): args, config (a ConfigError exits 2 with file:line: key: message), logging,
// participant, heartbeat; then `body` configures and runs the service. Exceptions from body are
// logged and exit 1. Under --check-config there is no participant and no heartbeat: body runs up
// to config_read()/activate(), then the whole file is checked by nadine-check-config beside the
// executable (every section, through every service's reader).
int run_service(int argc, char** argv, const std::string& service, const std::function<int(ServiceContext&)>& body,
                const ExtraOptions& extra = {});

}  // namespace nadine::dds
