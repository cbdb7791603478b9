#include "nadine/dds/service_node.h"

#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "nadine/common/clock.h"
#include "nadine/common/log.h"
#include "nadine/dds/topics.h"
#include "nadine/security/keystore.h"

namespace nadine::dds {

std::optional<ServiceArgs> parse_service_args(int argc, char** argv, const std::string& service, int& exit_code,
                                              const ExtraOptions& extra) {
  ServiceArgs args;
  CLI::App app("the " + service + " service of the Nadine robot (README.md of services/" + service + ")", service);
  app.add_option("--config", args.config_path, "the robot config (default: $NADINE_CONFIG, else configs/default.yaml)")
      ->type_name("FILE");
  app.add_option("--domain", args.domain, "DDS domain id (default: $NADINE_DOMAIN, else robot.domain)")
      ->type_name("N")
      ->check(CLI::Range(0, 232));
  app.add_option("--log-level", args.log_level, "log level (default: robot.log_level)")
      ->type_name("LEVEL")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "off"}));
  app.add_flag("--check-config", args.check_config,
               "read and validate the whole config file, then exit 0 (valid) or 2 (not); binds, opens and writes nothing");
  if (extra) extra(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    exit_code = app.exit(e) == 0 ? 0 : 2;  // help went to stdout, an error to stderr
    return std::nullopt;
  }
  return args;
}

namespace {

std::filesystem::path executable_dir() {
  std::error_code ec;
  const auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::filesystem::path(".") : self.parent_path();
}

// The rest of the file, every section through every service's reader: nadine-check-config beside
// this executable (a service cannot link the other services' readers). 0 valid, 2 not.
int check_whole_file(const std::string& service, const std::string& config_path) {
  const std::string checker = (executable_dir() / "nadine-check-config").string();
  if (::access(checker.c_str(), X_OK) != 0) {
    std::printf("%s: section checked; %s is not built, the other sections were not\n", service.c_str(),
                checker.c_str());
    return 0;
  }
  std::fflush(stdout);
  std::fflush(stderr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    const char* argv[] = {checker.c_str(), "--config", config_path.c_str(), "--quiet", nullptr};
    ::execv(checker.c_str(), const_cast<char**>(argv));
    _exit(127);
  }
  int status = 0;
  if (pid < 0 || ::waitpid(pid, &status, 0) != pid) return 2;
  return WIFEXITED(status) && WEXITSTATUS(status) == 0 ? 0 : 2;
}

}  // namespace

Heartbeat::Heartbeat(std::shared_ptr<Participant> participant, std::string service)
    : participant_(std::move(participant)), service_(std::move(service)), started_unix_ns_(wall_clock_now()) {
  auto pub = Publisher<nadine::Heartbeat>::create(participant_, topics::kHeartbeat);
  if (!pub) {
    log::error("heartbeat disabled: {}", pub.error().message);
    return;
  }
  publisher_ = std::move(pub).value();
  thread_ = std::thread([this] {
    while (running_.load()) {
      beat();
      for (int i = 0; i < 10 && running_.load(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  });
}

Heartbeat::~Heartbeat() {
  running_.store(false);
  if (thread_.joinable()) thread_.join();
  if (publisher_) {
    state_.store(LifecycleState::kFinalized);
    beat();
    nadine::Heartbeat key;
    key.service(service_);
    publisher_->dispose(key);
    publisher_->wait_for_acknowledgments(std::chrono::milliseconds(200));
  }
}

void Heartbeat::set_state(LifecycleState state) {
  state_.store(state);
  if (publisher_) beat();
}

void Heartbeat::beat() {
  nadine::Heartbeat hb;
  hb.service(service_);
  hb.pid(static_cast<uint32_t>(::getpid()));
  char host[64] = {0};
  ::gethostname(host, sizeof(host) - 1);
  hb.host(host);
  hb.state(static_cast<uint8_t>(state_.load()));
  hb.version(NADINE_VERSION);
  hb.stamp(wall_clock_now());
  hb.started_unix_ns(started_unix_ns_);
  publisher_->write(hb);
}

ServiceContext::ServiceContext(std::string service, ServiceArgs args, ConfigNode config, RobotConfig robot,
                               std::string config_path, std::shared_ptr<Participant> participant)
    : service_(std::move(service)),
      args_(std::move(args)),
      config_(std::move(config)),
      robot_(std::move(robot)),
      config_path_(std::move(config_path)),
      participant_(participant) {
  if (participant_) heartbeat_ = std::make_unique<Heartbeat>(participant_, service_);
  set_state(LifecycleState::kInactive);
}

namespace {
struct ConfigChecked {};
}  // namespace

std::shared_ptr<Participant> ServiceContext::participant() {
  // Under --check-config the participant is the first thing that would bind a port: the check of
  // this service's section ends here, as at config_read().
  if (!participant_) throw ConfigChecked{};
  return participant_;
}

void ServiceContext::config_read() {
  if (args_.check_config) throw ConfigChecked{};
}

void ServiceContext::activate() {
  if (args_.check_config) throw ConfigChecked{};
  set_state(LifecycleState::kActive);
}

std::string ServiceContext::data_dir() const {
  // resolve_data_dir creates the folder, and a check writes nothing: the check ends here.
  if (args_.check_config) throw ConfigChecked{};
  return resolve_data_dir(robot_, config_path_);
}

void ServiceContext::spin(const std::function<void()>& tick, std::chrono::milliseconds period) {
  auto next = std::chrono::steady_clock::now();
  while (!stop_requested()) {
    if (tick) tick();
    next += period;
    const auto now = std::chrono::steady_clock::now();
    if (next < now) next = now;  // fell behind: do not burst to catch up
    while (!stop_requested() && std::chrono::steady_clock::now() < next) {
      std::this_thread::sleep_for(std::min<std::chrono::steady_clock::duration>(next - std::chrono::steady_clock::now(),
                                                                                std::chrono::milliseconds(20)));
    }
  }
}

int run_service(int argc, char** argv, const std::string& service, const std::function<int(ServiceContext&)>& body,
                const ExtraOptions& extra) {
  use_loopback_profiles_by_default();
  try {
    int exit_code = 0;
    std::optional<ServiceArgs> parsed = parse_service_args(argc, argv, service, exit_code, extra);
    if (!parsed) return exit_code;
    ServiceArgs args = std::move(*parsed);
    install_stop_handlers();
    const std::string path = resolve_config_path(args.config_path);
    ConfigNode root = load_robot_config(path);
    RobotConfig robot = read_robot_config(root.child("robot"));
    log::init(service, args.log_level.empty() ? robot.log_level : args.log_level);
    // dds.keystore turns DDS Security and gRPC TLS on, like NADINE_KEYSTORE; the service runs as
    // its own identity whatever NADINE_IDENTITY says.
    // dds.vendor picks the middleware (NADINE_DDS_VENDOR, when set, wins: a test or `nadine up`
    // splitting a mesh sets it per process); dds.vendors: {service: vendor}, a mixed mesh from one
    // config (read whole, so a typo in another service's entry is caught by every service).
    const DdsSection dds_section = read_dds_section(root.child("dds"));
    const std::string& keystore = dds_section.keystore;
    configure_vendor(dds_section.vendor, "dds.vendor");
    if (auto own = dds_section.vendors.find(service); own != dds_section.vendors.end()) {
      configure_vendor(own->second, "dds.vendors." + service);
    }
    security::configure_process(keystore, path, service);
    const int domain = args.domain ? *args.domain : resolve_domain_id(robot.domain);
    if (args.check_config) {
      // No participant, no heartbeat: a check binds no port and joins no mesh.
      ServiceContext context(service, std::move(args), root, robot, path, nullptr);
      try {
        body(context);
        std::fprintf(stderr, "%s: --check-config: the service ended before config_read()\n", service.c_str());
        return 1;
      } catch (const ConfigChecked&) {
      }
      const int whole = check_whole_file(service, path);
      if (whole == 0) std::printf("%s: config %s is valid\n", service.c_str(), path.c_str());
      return whole;
    }
    log::info("starting: config {}, domain {}, DDS vendor {}, pid {}", path, domain, vendor_name(process_vendor()),
              ::getpid());
    auto participant = Participant::create(domain, service);
    if (!participant) {
      log::error("{}", participant.error().describe());
      return 1;
    }
    ServiceContext context(service, std::move(args), root, robot, path, participant.value());
    int code = 0;
    try {
      code = body(context);
    } catch (const ConfigChecked&) {
      return 0;  // not reached: check_config is false here
    }
    context.set_state(LifecycleState::kFinalized);
    log::info("stopped (exit {})", code);
    return code;
  } catch (const ConfigError& e) {
    std::fprintf(stderr, "%s: config error: %s\n", service.c_str(), e.what());
    return 2;
  } catch (const std::exception& e) {
    log::error("fatal: {}", e.what());
    return 1;
  }
}

}  // namespace nadine::dds
