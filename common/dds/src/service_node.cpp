#include "nadine/dds/service_node.h"

#include <unistd.h>

#include <cstdio>
#include <iostream>

#include "nadine/common/clock.h"
#include "nadine/common/log.h"
#include "nadine/dds/topics.h"
#include "nadine/security/keystore.h"

namespace nadine::dds {

ServiceArgs parse_service_args(int argc, char** argv) {
  ServiceArgs args;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](const char* flag) -> std::string {
      if (i + 1 >= argc) throw ConfigError(std::string(flag) + " needs a value");
      return argv[++i];
    };
    if (a == "--config") {
      args.config_path = value("--config");
    } else if (a == "--domain") {
      args.domain = std::stoi(value("--domain"));
    } else if (a == "--log-level") {
      args.log_level = value("--log-level");
    } else if (a == "--check-config") {
      args.check_config = true;
    } else if (a == "--help" || a == "-h") {
      std::printf("usage: %s [--config FILE] [--domain N] [--log-level LEVEL] [--check-config] ...\n", argv[0]);
      std::exit(0);
    } else {
      args.rest.push_back(a);
    }
  }
  return args;
}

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
      participant_(participant),
      heartbeat_(participant, service_) {
  heartbeat_.set_state(LifecycleState::kInactive);
}

namespace {
struct ConfigChecked {};
}  // namespace

void ServiceContext::activate() {
  if (args_.check_config) throw ConfigChecked{};
  heartbeat_.set_state(LifecycleState::kActive);
}

std::string ServiceContext::data_dir() const { return resolve_data_dir(robot_, config_path_); }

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

int run_service(int argc, char** argv, const std::string& service, const std::function<int(ServiceContext&)>& body) {
  use_loopback_profiles_by_default();
  install_stop_handlers();
  try {
    ServiceArgs args = parse_service_args(argc, argv);
    const std::string path = resolve_config_path(args.config_path);
    ConfigNode root = load_robot_config(path);
    RobotConfig robot = read_robot_config(root.child("robot"));
    log::init(service, args.log_level.empty() ? robot.log_level : args.log_level);
    // dds.keystore turns DDS Security and gRPC TLS on, like NADINE_KEYSTORE; the service runs as
    // its own identity whatever NADINE_IDENTITY says.
    ConfigNode dds_section = root.child("dds");
    std::string keystore;
    dds_section.get("keystore", keystore);
    // dds.vendor picks the middleware (NADINE_DDS_VENDOR, when set, wins: a test or `nadine up`
    // splitting a mesh sets it per process).
    std::string vendor(vendor_name(kDefaultVendor));
    dds_section.get_choice("vendor", vendor, {"fastdds", "cyclonedds"});
    configure_vendor(vendor, "dds.vendor");
    // dds.vendors: {service: vendor}, a mixed mesh from one config (read whole, so a typo in
    // another service's entry is caught by every service).
    ConfigNode per_service = dds_section.child("vendors");
    for (const std::string& name : per_service.keys()) {
      std::string own;
      per_service.get_choice(name, own, {"fastdds", "cyclonedds"});
      if (name == service) configure_vendor(own, "dds.vendors." + name);
    }
    per_service.finish();
    dds_section.finish();
    security::configure_process(keystore, path, service);
    const int domain = args.domain ? *args.domain : resolve_domain_id(robot.domain);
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
      std::printf("%s: config %s is valid\n", service.c_str(), path.c_str());
      return 0;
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
