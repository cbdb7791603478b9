// nadine bench dds: round-trip latency through the project's Fast DDS wrapper on loopback, beside
// Cyclone's ddsperf measured in the same run on the same machine with the loopback configuration.
//
//   nadine bench dds [--duration S] [--rate HZ] [--domain N]
//
// For each size (64 B, 100 KiB, 1 MiB): a pong process echoes what a ping process sends at a fixed
// rate; the ping side times each round trip on the monotonic clock. ddsperf runs the same case
// (`ddsperf ping RATEHz size N` against `ddsperf pong`), and its per-second p50/p99 lines are
// reduced by their median, as specs/dds.md §8.2 does.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstring>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "nadine/common/clock.h"
#include "nadine/dds/endpoint.h"

namespace ndds = nadine::dds;
using nadine::Nanos;
using nadine::SystemClock;
using namespace std::chrono_literals;

namespace {

// Bench-only topics on the VideoFrame type (a sequence of octets): reliable, like ddsperf's default.
const ndds::TopicSpec kPing{"bench/ping", "nadine::VideoFrame", {ndds::Reliability::kReliable, 16, ndds::Durability::kVolatile}, "", ""};
const ndds::TopicSpec kPong{"bench/pong", "nadine::VideoFrame", {ndds::Reliability::kReliable, 16, ndds::Durability::kVolatile}, "", ""};

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const double idx = p * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(idx);
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (v[hi] - v[lo]) * (idx - static_cast<double>(lo));
}

int run_pong(int domain) {
  auto participant = ndds::Participant::create(domain, "bench-pong").value();
  auto pub = ndds::Publisher<nadine::VideoFrame>::create(participant, kPong).value();
  auto sub = ndds::Subscriber<nadine::VideoFrame>::create(participant, kPing, [&](const nadine::VideoFrame& f) { pub->write(f); }).value();
  while (getppid() != 1) std::this_thread::sleep_for(100ms);  // ends with its parent
  return 0;
}

struct Figures {
  double p50_us = 0, p99_us = 0, mean_us = 0;
  std::size_t count = 0;
};

Figures run_wrapper_case(int domain, std::size_t size, double rate, double duration_s) {
  auto participant = ndds::Participant::create(domain, "bench-ping").value();
  std::mutex m;
  std::condition_variable cv;
  std::vector<double> rtts;
  uint32_t waiting_for = 0;
  bool answered = false;
  auto pub = ndds::Publisher<nadine::VideoFrame>::create(participant, kPing).value();
  auto sub = ndds::Subscriber<nadine::VideoFrame>::create(participant, kPong, [&](const nadine::VideoFrame& f) {
               const Nanos now = SystemClock::instance().now();
               std::lock_guard lock(m);
               if (f.seq() != waiting_for) return;
               rtts.push_back(static_cast<double>(now - f.stamp()) / 1000.0);
               answered = true;
               cv.notify_all();
             }).value();
  pub->wait_for_matched(1, 10s);
  sub->wait_for_matched(1, 10s);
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
      std::lock_guard lock(m);
      waiting_for = seq;
      answered = false;
    }
    frame.stamp(SystemClock::instance().now());
    pub->write(frame);
    std::unique_lock lock(m);
    cv.wait_for(lock, 1s, [&] { return answered; });
  }
  Figures f;
  std::lock_guard lock(m);
  f.count = rtts.size();
  f.p50_us = percentile(rtts, 0.5);
  f.p99_us = percentile(rtts, 0.99);
  double sum = 0;
  for (double r : rtts) sum += r;
  f.mean_us = rtts.empty() ? 0 : sum / static_cast<double>(rtts.size());
  return f;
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
      means.push_back(to_us(m[1], m[2]));
      p50s.push_back(to_us(m[3], m[4]));
      p99s.push_back(to_us(m[5], m[6]));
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

}  // namespace

int main(int argc, char** argv) {
  ndds::use_loopback_profiles_by_default();
  double duration = 10, rate = 30;
  int domain = 87;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "pong" && i + 1 < argc) return run_pong(std::stoi(argv[i + 1]));
    if (a == "--duration" && i + 1 < argc) duration = std::stod(argv[++i]);
    if (a == "--rate" && i + 1 < argc) rate = std::stod(argv[++i]);
    if (a == "--domain" && i + 1 < argc) domain = std::stoi(argv[++i]);
  }
  std::printf("# DDS round trip on loopback, %.0f Hz, %.0f s per case, reliable, two processes\n", rate, duration);
  std::printf("%-8s | %-30s | %-30s | %s\n", "size", "nadine wrapper (Fast DDS 2.9)", "ddsperf (Cyclone 0.10)", "p50 ratio");
  std::printf("%-8s | %9s %9s %9s | %9s %9s %9s |\n", "", "p50 us", "p99 us", "samples", "p50 us", "p99 us", "samples");
  for (std::size_t size : {std::size_t{64}, std::size_t{100 * 1024}, std::size_t{1024 * 1024}}) {
    const pid_t pong = fork();
    if (pong == 0) {
      execl(argv[0], argv[0], "pong", std::to_string(domain).c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
    const Figures w = run_wrapper_case(domain, size, rate, duration);
    kill(pong, SIGTERM);
    waitpid(pong, nullptr, 0);
    const Figures c = run_ddsperf_case(domain + 1, size, rate, duration);
    std::printf("%-8s | %9.1f %9.1f %9zu | %9.1f %9.1f %9zu | %.2f\n", size_arg(size).c_str(), w.p50_us, w.p99_us, w.count,
                c.p50_us, c.p99_us, c.count, c.p50_us > 0 ? w.p50_us / c.p50_us : 0.0);
    std::fflush(stdout);
  }
  return 0;
}
