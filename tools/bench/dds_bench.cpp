// nadine bench dds: round-trip latency through the project's DDS wrapper on loopback, on each vendor
// (Fast DDS and the Cyclone DDS backend), beside raw Fast DDS and Cyclone's ddsperf measured in the
// same run on the same machine with the loopback configurations.
//
//   nadine bench dds [--duration S] [--rate HZ] [--domain N] [--secure] [--cases LIST]
//
// --cases: a comma-separated subset of fastdds,cyclonedds,raw,ddsperf (default: all four); the
// cases left out print zeros.
//
// For each size (64 B, 100 KiB, 1 MiB): a pong process echoes what a ping process sends at a fixed
// rate; the ping side times each round trip on the monotonic clock. Four columns: the project's
// wrapper on Fast DDS; the same wrapper code on its Cyclone DDS backend (both processes
// NADINE_DDS_VENDOR=cyclonedds in effect); a raw Fast DDS pair written straight against the vendor API with its default writer
// settings (the same profile file, types and reliability) — the wrapper's own cost is the ratio
// of these two; and Cyclone's ddsperf, the reference peer. ddsperf runs the same case
// (`ddsperf ping RATEHz size N` against `ddsperf pong`), and its per-second p50/p99 lines are
// reduced by their median, as specs/dds.md §8.2 does. ddsperf prints HALF the round trip (its
// pong handler records (now - sent) / 2, ddsperf.c update_roundtrip's caller, Cyclone 0.10.2):
// its figures are doubled here so that every column is a whole round trip.
//
// --secure: the cost of DDS Security instead. For each size the wrapper pair runs twice in the same
// run, plain and secured (a keystore made for the run by tools/security: PKI-DH, Access-Permissions,
// AES-GCM-GMAC, the robot's governance — discovery, liveliness and data encrypted, RTPS signed).
#include <CLI/CLI.hpp>
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <optional>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>

#include "nadine/common/clock.h"
#include "nadine/dds/endpoint.h"
#include "nadine/security/keystore.h"
#include "nadine/security_tool/keystore_builder.h"

namespace ndds = nadine::dds;
using nadine::Nanos;
using nadine::SystemClock;
using namespace std::chrono_literals;

namespace {

// Bench-only topics on the VideoFrame type (a sequence of octets): reliable, like ddsperf's default.
const ndds::TopicSpec kPing{"bench/ping", "nadine::VideoFrame", {ndds::Reliability::kReliable, 16, ndds::Durability::kVolatile}, "", ""};
const ndds::TopicSpec kPong{"bench/pong", "nadine::VideoFrame", {ndds::Reliability::kReliable, 16, ndds::Durability::kVolatile}, "", ""};


// ------------------------------------------------------------------ raw Fast DDS, no wrapper

namespace fdds = eprosima::fastdds::dds;

// One participant with a ping and a pong topic, written as a Fast DDS user would: default
// participant QoS from the profile file, default writer QoS (synchronous publishing) made reliable
// keep-last 16, a listener that takes on the receive thread.
class RawPair : public fdds::DataReaderListener {
 public:
  RawPair(int domain, const char* write_topic, const char* read_topic, std::function<void(nadine::VideoFrame&)> on_sample)
      : on_sample_(std::move(on_sample)) {
    auto* factory = fdds::DomainParticipantFactory::get_instance();
    factory->load_profiles();
    fdds::DomainParticipantQos pqos;
    factory->get_default_participant_qos(pqos);
    participant_ = factory->create_participant(domain, pqos);
    fdds::TypeSupport type(new nadine::VideoFramePubSubType());
    type.register_type(participant_);
    auto* wt = participant_->create_topic(write_topic, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    auto* rt = participant_->create_topic(read_topic, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
    fdds::DataWriterQos wq = fdds::DATAWRITER_QOS_DEFAULT;
    wq.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
    wq.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
    wq.history().depth = 16;
    fdds::DataReaderQos rq = fdds::DATAREADER_QOS_DEFAULT;
    rq.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
    rq.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
    rq.history().depth = 16;
    writer_ = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT)->create_datawriter(wt, wq);
    reader_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT)->create_datareader(rt, rq, this);
  }
  ~RawPair() override {
    reader_->set_listener(nullptr);
    participant_->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }
  void write(nadine::VideoFrame& frame) { writer_->write(&frame); }
  void wait_for_matched() {
    for (int i = 0; i < 1000; ++i) {
      fdds::PublicationMatchedStatus w;
      fdds::SubscriptionMatchedStatus r;
      writer_->get_publication_matched_status(w);
      reader_->get_subscription_matched_status(r);
      if (w.current_count > 0 && r.current_count > 0) return;
      std::this_thread::sleep_for(10ms);
    }
  }

 private:
  void on_data_available(fdds::DataReader* reader) override {
    fdds::SampleInfo info;
    while (reader->take_next_sample(&sample_, &info) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
      if (info.valid_data) on_sample_(sample_);
    }
  }
  std::function<void(nadine::VideoFrame&)> on_sample_;
  nadine::VideoFrame sample_;
  fdds::DomainParticipant* participant_ = nullptr;
  fdds::DataWriter* writer_ = nullptr;
  fdds::DataReader* reader_ = nullptr;
};

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const double idx = p * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(idx);
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (v[hi] - v[lo]) * (idx - static_cast<double>(lo));
}

struct Figures {
  double p50_us = 0, p99_us = 0, mean_us = 0;
  std::size_t count = 0;
};

// The ping side of either pair: sends one frame per period and waits for its echo.
class Pinger {
 public:
  void received(const nadine::VideoFrame& f) {
    const Nanos now = SystemClock::instance().now();
    std::lock_guard lock(m_);
    if (f.seq() != waiting_for_) return;
    rtts_.push_back(static_cast<double>(now - f.stamp()) / 1000.0);
    answered_ = true;
    cv_.notify_all();
  }

  Figures run(const std::function<void(nadine::VideoFrame&)>& write, std::size_t size, double rate, double duration_s) {
    nadine::VideoFrame frame;
    frame.encoding("bench");
    frame.data(std::vector<uint8_t>(size, 0x5a));
    const auto period = std::chrono::nanoseconds(static_cast<long>(1e9 / rate));
    auto next = std::chrono::steady_clock::now();
    const auto end = next + std::chrono::milliseconds(static_cast<long>(duration_s * 1000));
    for (uint32_t seq = 1; std::chrono::steady_clock::now() < end; ++seq) {
      std::this_thread::sleep_until(next);
      next += period;
      frame.seq(seq);
      {
        std::lock_guard lock(m_);
        waiting_for_ = seq;
        answered_ = false;
      }
      frame.stamp(SystemClock::instance().now());
      write(frame);
      std::unique_lock lock(m_);
      cv_.wait_for(lock, 1s, [&] { return answered_; });
    }
    Figures f;
    std::lock_guard lock(m_);
    f.count = rtts_.size();
    f.p50_us = percentile(rtts_, 0.5);
    f.p99_us = percentile(rtts_, 0.99);
    double sum = 0;
    for (double r : rtts_) sum += r;
    f.mean_us = rtts_.empty() ? 0 : sum / static_cast<double>(rtts_.size());
    return f;
  }

 private:
  std::mutex m_;
  std::condition_variable cv_;
  std::vector<double> rtts_;
  uint32_t waiting_for_ = 0;
  bool answered_ = false;
};

void wait_for_parent_exit() {
  while (getppid() != 1) std::this_thread::sleep_for(100ms);
}

ndds::Vendor vendor_of(const std::string& kind) {
  return kind == "cyclone" ? ndds::Vendor::kCycloneDds : ndds::Vendor::kFastDds;
}

int run_pong(const std::string& kind, int domain) {
  if (kind == "raw") {
    RawPair* self = nullptr;
    RawPair pair(domain, "bench/pong", "bench/ping", [&](nadine::VideoFrame& f) { self->write(f); });
    self = &pair;
    wait_for_parent_exit();
    return 0;
  }
  auto participant = ndds::Participant::create(domain, "bench-pong", nadine::security::active_identity("bench-pong", true),
                                               vendor_of(kind)).value();
  auto pub = ndds::Publisher<nadine::VideoFrame>::create(participant, kPong).value();
  auto sub = ndds::Subscriber<nadine::VideoFrame>::create(participant, kPing, [&](const nadine::VideoFrame& f) { pub->write(f); }).value();
  wait_for_parent_exit();
  return 0;
}

Figures run_wrapper_case(int domain, std::size_t size, double rate, double duration_s,
                         const std::optional<nadine::security::IdentityFiles>& identity = std::nullopt,
                         ndds::Vendor vendor = ndds::Vendor::kFastDds) {
  auto participant = ndds::Participant::create(domain, "bench-ping", identity, vendor).value();
  Pinger pinger;
  auto pub = ndds::Publisher<nadine::VideoFrame>::create(participant, kPing).value();
  auto sub = ndds::Subscriber<nadine::VideoFrame>::create(participant, kPong, [&](const nadine::VideoFrame& f) {
               pinger.received(f);
             }).value();
  pub->wait_for_matched(1, 10s);
  sub->wait_for_matched(1, 10s);
  return pinger.run([&](nadine::VideoFrame& f) { pub->write(f); }, size, rate, duration_s);
}

Figures run_raw_case(int domain, std::size_t size, double rate, double duration_s) {
  Pinger pinger;
  RawPair pair(domain, "bench/ping", "bench/pong", [&](nadine::VideoFrame& f) { pinger.received(f); });
  pair.wait_for_matched();
  return pinger.run([&](nadine::VideoFrame& f) { pair.write(f); }, size, rate, duration_s);
}

// Runs the echo side as a child process of this program for the duration of `measure`.
template <class Measure>
Figures with_pong(const char* self, const char* kind, int domain, Measure measure) {
  const pid_t pong = fork();
  if (pong == 0) {
    execl(self, self, "pong", kind, std::to_string(domain).c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  const Figures f = measure();
  kill(pong, SIGTERM);
  waitpid(pong, nullptr, 0);
  return f;
}

long read_sysctl(const char* path) {
  long value = -1;
  if (FILE* f = std::fopen(path, "r")) {
    if (std::fscanf(f, "%ld", &value) != 1) value = -1;
    std::fclose(f);
  }
  return value;
}

std::string size_arg(std::size_t size) {
  if (size >= 1024 * 1024) return std::to_string(size / (1024 * 1024)) + "M";
  if (size >= 1024) return std::to_string(size / 1024) + "k";
  return std::to_string(size);
}

double to_us(const std::string& value, const std::string& unit) {
  const double v = std::stod(value);
  if (unit == "ns") return v / 1000;
  if (unit == "ms") return v * 1000;
  if (unit == "s") return v * 1e6;
  return v;
}

// Runs ddsperf pong + ping; returns the medians of its per-second p50 and p99 lines.
Figures run_ddsperf_case(int domain, std::size_t size, double rate, double duration_s) {
  const std::string dom = std::to_string(domain);
  const pid_t pong = fork();
  if (pong == 0) {
    const int devnull = open("/dev/null", O_WRONLY);
    dup2(devnull, STDOUT_FILENO);
    dup2(devnull, STDERR_FILENO);
    execlp("ddsperf", "ddsperf", "-i", dom.c_str(), "pong", static_cast<char*>(nullptr));
    _exit(127);
  }
  const std::string cmd = "ddsperf -i " + dom + " -D " + std::to_string(static_cast<int>(duration_s)) +
                          " -Qminmatch:1 -Qinitwait:5 ping " + std::to_string(static_cast<int>(rate)) + "Hz size " +
                          size_arg(size) + " 2>&1";
  FILE* out = popen(cmd.c_str(), "r");
  std::vector<double> p50s, p99s, means;
  std::size_t count = 0;
  const std::regex line(R"(mean ([0-9.]+)(ns|us|ms|s) .*50% ([0-9.]+)(ns|us|ms|s) .*99% ([0-9.]+)(ns|us|ms|s) .*cnt ([0-9]+))");
  std::array<char, 4096> buffer{};
  while (out && fgets(buffer.data(), buffer.size(), out)) {
    std::smatch m;
    const std::string text(buffer.data());
    if (std::regex_search(text, m, line)) {
      // Doubled: ddsperf's latencies are round trip / 2 (see the top of this file).
      means.push_back(2 * to_us(m[1], m[2]));
      p50s.push_back(2 * to_us(m[3], m[4]));
      p99s.push_back(2 * to_us(m[5], m[6]));
      count += std::stoul(m[7]);
    }
  }
  if (out) pclose(out);
  kill(pong, SIGTERM);
  waitpid(pong, nullptr, 0);
  Figures f;
  f.count = count;
  f.p50_us = percentile(p50s, 0.5);
  f.p99_us = percentile(p99s, 0.5);
  f.mean_us = percentile(means, 0.5);
  return f;
}

// Plain and secured wrapper pairs in the same run. The pong child takes the keystore from
// NADINE_KEYSTORE (its identity is its participant's name, bench-pong).
int run_secure(const char* self, int domain, double rate, double duration) {
  namespace fs = std::filesystem;
  const fs::path keystore = fs::temp_directory_path() / ("nadine-bench-keystore-" + std::to_string(getpid()));
  fs::remove_all(keystore);
  nadine::security_tool::IssueOptions options;
  options.days = 1;
  auto made = nadine::security_tool::init_keystore(keystore, options);
  if (made) made = nadine::security_tool::add_identity(keystore, "bench-ping", nadine::security_tool::Grants{{"bench/ping"}, {"bench/pong"}}, options);
  if (made) made = nadine::security_tool::add_identity(keystore, "bench-pong", nadine::security_tool::Grants{{"bench/pong"}, {"bench/ping"}}, options);
  if (!made) {
    std::fprintf(stderr, "nadine bench dds --secure: %s\n", made.error().message.c_str());
    return 1;
  }
  const auto ping_identity = nadine::security::identity_files(keystore, "bench-ping", true, "bench keystore");
  std::printf("# DDS round trip on loopback, %.0f Hz, %.0f s per case, reliable, two processes, the nadine wrapper\n", rate,
              duration);
  std::printf("# secured: PKI-DH + Access-Permissions + AES-GCM-GMAC; governance: discovery, liveliness, data and\n"
              "# metadata ENCRYPT, RTPS SIGN (tools/security); keystore %s\n", keystore.c_str());
  std::printf("%-6s | %-25s | %-25s | %s\n", "size", "plain", "secured", "p50 ratio secured/plain");
  std::printf("%-6s | %7s %7s %9s | %7s %7s %9s |\n", "", "p50 us", "p99 us", "samples", "p50 us", "p99 us", "samples");
  for (std::size_t size : {std::size_t{64}, std::size_t{100 * 1024}, std::size_t{1024 * 1024}}) {
    unsetenv("NADINE_KEYSTORE");
    const Figures plain = with_pong(self, "wrapper", domain, [&] { return run_wrapper_case(domain, size, rate, duration); });
    setenv("NADINE_KEYSTORE", keystore.c_str(), 1);
    const Figures secured = with_pong(self, "wrapper", domain + 1, [&] {
      return run_wrapper_case(domain + 1, size, rate, duration, ping_identity);
    });
    unsetenv("NADINE_KEYSTORE");
    std::printf("%-6s | %7.1f %7.1f %9zu | %7.1f %7.1f %9zu | %.2f\n", size_arg(size).c_str(), plain.p50_us, plain.p99_us,
                plain.count, secured.p50_us, secured.p99_us, secured.count,
                plain.p50_us > 0 ? secured.p50_us / plain.p50_us : 0.0);
    std::fflush(stdout);
  }
  fs::remove_all(keystore);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  ndds::use_loopback_profiles_by_default();
  double duration = 10, rate = 30;
  int domain = 87;
  bool secure = false;
  std::string cases = "fastdds,cyclonedds,raw,ddsperf";
  // `pong ADDR DOMAIN`: the peer process this benchmark starts itself.
  if (argc == 4 && std::string(argv[1]) == "pong") return run_pong(argv[2], std::stoi(argv[3]));
  CLI::App app("round-trip latency of the DDS wrapper beside raw Fast DDS and Cyclone's ddsperf, two processes",
               "nadine bench dds");
  app.add_option("--duration", duration, "seconds per case")->capture_default_str()->check(CLI::Range(0.1, 3600.0));
  app.add_option("--rate", rate, "pings per second")->capture_default_str()->check(CLI::Range(0.1, 100000.0));
  app.add_option("--domain", domain, "DDS domain id")->capture_default_str()->check(CLI::Range(0, 232));
  app.add_flag("--secure", secure, "the same with DDS Security on (a keystore made for the run)");
  app.add_option("--cases", cases, "comma-separated: fastdds, cyclonedds (the wrapper on each vendor), raw, ddsperf")
      ->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  auto wanted = [&](const std::string& name) { return ("," + cases + ",").find("," + name + ",") != std::string::npos; };
  if (secure) return run_secure(argv[0], domain, rate, duration);
  std::printf("# DDS round trip on loopback, %.0f Hz, %.0f s per case, reliable, two processes\n", rate, duration);
  // The profile asks for 4 MiB socket buffers; the kernel grants at most rmem_max.
  const long rmem_max = read_sysctl("/proc/sys/net/core/rmem_max");
  std::printf("# net.core.rmem_max = %ld bytes%s\n", rmem_max,
              rmem_max < 4194304 ? " (below the profile's 4 MiB: large samples will be dropped and repaired)" : "");
  std::printf("%-6s | %-25s | %-25s | %-25s | %-25s | %s\n", "size", "nadine wrapper, Fast DDS", "nadine wrapper, Cyclone",
              "raw Fast DDS 2.9", "ddsperf (Cyclone 0.10) x2", "p50 ratios: wrapper-fastdds/raw, /ddsperf; wrapper-cyclone/ddsperf");
  std::printf("%-6s | %7s %7s %9s | %7s %7s %9s | %7s %7s %9s | %7s %7s %9s |\n", "", "p50 us", "p99 us", "samples",
              "p50 us", "p99 us", "samples", "p50 us", "p99 us", "samples", "p50 us", "p99 us", "samples");
  for (std::size_t size : {std::size_t{64}, std::size_t{100 * 1024}, std::size_t{1024 * 1024}}) {
    Figures w, y, r, c;
    if (wanted("fastdds")) {
      w = with_pong(argv[0], "wrapper", domain, [&] { return run_wrapper_case(domain, size, rate, duration); });
    }
    if (wanted("cyclonedds")) {
      y = with_pong(argv[0], "cyclone", domain + 3, [&] {
        return run_wrapper_case(domain + 3, size, rate, duration, std::nullopt, ndds::Vendor::kCycloneDds);
      });
    }
    if (wanted("raw")) r = with_pong(argv[0], "raw", domain + 1, [&] { return run_raw_case(domain + 1, size, rate, duration); });
    if (wanted("ddsperf")) c = run_ddsperf_case(domain + 2, size, rate, duration);
    auto ratio = [](double a, double b) { return b > 0 ? a / b : 0.0; };
    std::printf("%-6s | %7.1f %7.1f %9zu | %7.1f %7.1f %9zu | %7.1f %7.1f %9zu | %7.1f %7.1f %9zu | %.2f %.2f %.2f\n",
                size_arg(size).c_str(), w.p50_us, w.p99_us, w.count, y.p50_us, y.p99_us, y.count, r.p50_us, r.p99_us,
                r.count, c.p50_us, c.p99_us, c.count, ratio(w.p50_us, r.p50_us), ratio(w.p50_us, c.p50_us),
                ratio(y.p50_us, c.p50_us));
    std::fflush(stdout);
  }
  return 0;
}
