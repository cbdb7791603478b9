// nadine-spy (run as `nadine spy ...`): list | echo TOPIC | hz TOPIC | record FILE | replay FILE.
// Built on Cyclone DDS while the services use Fast DDS: every trace crosses vendors.
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include "nadine/common/clock.h"
#include "nadine/common/lifecycle.h"
#include "nadine/common/robot_config.h"
#include "nadine/dds/environment.h"
#include "nadine/dds/topics.h"
#include "nadine/spy/cyclone_bus.h"
#include "nadine/spy/recording.h"

using namespace nadine;
using namespace std::chrono_literals;
using nlohmann::json;

namespace {

struct Args {
  std::string command;
  std::vector<std::string> positional;
  std::map<std::string, std::string> flags;
  bool has(const std::string& f) const { return flags.count(f) > 0; }
  std::string get(const std::string& f, const std::string& fallback) const {
    auto it = flags.find(f);
    return it == flags.end() ? fallback : it->second;
  }
};

Args parse(int argc, char** argv) {
  static const std::set<std::string> kValueFlags = {"--config", "--domain", "--count", "--duration", "--rate",
                                                    "--topics", "--wait-ms"};
  Args a;
  for (int i = 1; i < argc; ++i) {
    std::string arg = argv[i];
    if (kValueFlags.count(arg)) {
      if (i + 1 >= argc) throw std::invalid_argument(arg + " needs a value");
      a.flags[arg] = argv[++i];
    } else if (arg.rfind("--", 0) == 0) {
      a.flags[arg] = "1";
    } else if (a.command.empty()) {
      a.command = arg;
    } else {
      a.positional.push_back(arg);
    }
  }
  return a;
}

int domain_of(const Args& a) {
  if (a.has("--domain")) return std::stoi(a.get("--domain", "0"));
  ConfigNode root = load_robot_config(resolve_config_path(a.get("--config", "")));
  return dds::resolve_domain_id(read_robot_config(root.child("robot")).domain);
}

// Long strings (base64 pixels, audio) would flood a terminal: shorten them unless --full.
void shorten(json& j) {
  if (j.is_string()) {
    const auto& s = j.get_ref<const std::string&>();
    if (s.size() > 120) j = s.substr(0, 60) + "…(" + std::to_string(s.size()) + " chars)";
  } else if (j.is_array() && j.size() > 32) {
    const std::size_t n = j.size();
    j.erase(j.begin() + 16, j.end());
    j.push_back("…(" + std::to_string(n) + " items)");
  } else if (j.is_structured()) {
    for (auto& item : j) shorten(item);
  }
}

int usage() {
  std::fprintf(stderr,
               "usage: nadine spy list [--wait-ms N]\n"
               "       nadine spy echo TOPIC [--count N] [--full]\n"
               "       nadine spy hz TOPIC [--duration S]\n"
               "       nadine spy record FILE [--duration S] [--topics a,b] [--video]\n"
               "       nadine spy replay FILE [--rate R] [--wait-ms N]\n"
               "       (all take --domain N / --config FILE)\n");
  return 2;
}

int cmd_list(const Args& a, spy::CycloneBus& bus) {
  const auto endpoints = bus.discover(std::chrono::milliseconds(std::stoi(a.get("--wait-ms", "1500"))));
  std::map<std::string, std::pair<int, int>> counts;  // topic -> writers, readers
  std::map<std::string, std::string> types;
  for (const auto& e : endpoints) {
    if (e.topic.rfind("DCPS", 0) == 0) continue;
    auto& c = counts[e.topic];
    (e.writer ? c.first : c.second)++;
    types[e.topic] = e.type_name;
  }
  std::printf("%-28s %-24s %7s %7s  %s\n", "TOPIC", "TYPE", "WRITERS", "READERS", "RATE");
  for (const dds::TopicSpec* spec : dds::all_topics()) {
    const auto c = counts[std::string(spec->name)];
    std::printf("%-28s %-24s %7d %7d  %s\n", std::string(spec->name).c_str(), std::string(spec->type_name).c_str(), c.first,
                c.second, std::string(spec->rate).c_str());
    counts.erase(std::string(spec->name));
  }
  for (const auto& [topic, c] : counts) {
    std::printf("%-28s %-24s %7d %7d  (not in the topic table)\n", topic.c_str(), types[topic].c_str(), c.first, c.second);
  }
  return 0;
}

int cmd_echo(const Args& a, spy::CycloneBus& bus) {
  if (a.positional.empty()) return usage();
  const long limit = std::stol(a.get("--count", "0"));
  const bool full = a.has("--full");
  std::mutex m;
  std::condition_variable cv;
  long seen = 0;
  auto status = bus.subscribe(a.positional[0], [&](const spy::ReceivedSample& s) {
    json sample = s.sample;
    if (!full) shorten(sample);
    std::lock_guard lock(m);
    if (limit > 0 && seen >= limit) return;
    std::printf("%s\n", sample.dump().c_str());
    std::fflush(stdout);
    ++seen;
    cv.notify_all();
  });
  if (!status) {
    std::fprintf(stderr, "nadine spy: %s\n", status.error().message.c_str());
    return 1;
  }
  std::unique_lock lock(m);
  while (!stop_requested() && (limit == 0 || seen < limit)) cv.wait_for(lock, 100ms);
  return 0;
}

int cmd_hz(const Args& a, spy::CycloneBus& bus) {
  if (a.positional.empty()) return usage();
  std::atomic<long> count{0};
  auto status = bus.subscribe(a.positional[0], [&](const spy::ReceivedSample&) { count++; });
  if (!status) {
    std::fprintf(stderr, "nadine spy: %s\n", status.error().message.c_str());
    return 1;
  }
  const double duration = std::stod(a.get("--duration", "0"));
  const auto start = std::chrono::steady_clock::now();
  long total = 0;
  while (!stop_requested()) {
    wait_for_stop(1s);
    const long n = count.exchange(0);
    total += n;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("%s: %ld Hz (average %.1f Hz over %.0f s)\n", a.positional[0].c_str(), n, total / elapsed, elapsed);
    std::fflush(stdout);
    if (duration > 0 && elapsed >= duration) break;
  }
  return 0;
}

int cmd_record(const Args& a, spy::CycloneBus& bus) {
  if (a.positional.empty()) return usage();
  std::vector<std::string> topics;
  if (a.has("--topics")) {
    std::stringstream s(a.get("--topics", ""));
    for (std::string t; std::getline(s, t, ',');) topics.push_back(t);
  } else {
    for (const dds::TopicSpec* spec : dds::all_topics()) {
      // Raw video is large; it is recorded only when asked for.
      if (spec->name == dds::topics::kVideoFrame.name && !a.has("--video")) continue;
      topics.emplace_back(spec->name);
    }
  }
  spy::RecordingWriter writer(a.positional[0], topics);
  if (!writer.ok()) {
    std::fprintf(stderr, "nadine spy: cannot write %s\n", a.positional[0].c_str());
    return 1;
  }
  for (const auto& t : topics) {
    auto status = bus.subscribe(t, [&](const spy::ReceivedSample& s) { writer.write(s); });
    if (!status) {
      std::fprintf(stderr, "nadine spy: %s\n", status.error().message.c_str());
      return 1;
    }
  }
  std::fprintf(stderr, "recording %zu topics to %s; Ctrl-C stops\n", topics.size(), a.positional[0].c_str());
  const double duration = std::stod(a.get("--duration", "0"));
  const auto start = std::chrono::steady_clock::now();
  while (!stop_requested()) {
    wait_for_stop(100ms);
    if (duration > 0 && std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() >= duration) break;
  }
  std::fprintf(stderr, "recorded %ld samples\n", writer.count());
  return 0;
}

int cmd_replay(const Args& a, spy::CycloneBus& bus) {
  if (a.positional.empty()) return usage();
  auto recording = spy::read_recording(a.positional[0]);
  if (!recording) {
    std::fprintf(stderr, "nadine spy: %s\n", recording.error().message.c_str());
    return 1;
  }
  const double rate = std::stod(a.get("--rate", "1"));
  if (!(rate > 0)) {
    std::fprintf(stderr, "nadine spy: --rate must be > 0\n");
    return 2;
  }
  const auto wait = std::chrono::milliseconds(std::stoi(a.get("--wait-ms", "1000")));
  const long sent = spy::replay(*recording, bus, rate, wait, SystemClock::instance(),
                                [](Nanos until) {
                                  while (!stop_requested() && SystemClock::instance().now() < until)
                                    std::this_thread::sleep_for(std::chrono::nanoseconds(
                                        std::min<Nanos>(until - SystemClock::instance().now(), millis(20))));
                                });
  std::fprintf(stderr, "replayed %ld of %zu samples\n", sent, recording->samples.size());
  return sent == static_cast<long>(recording->samples.size()) ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  dds::use_loopback_profiles_by_default();
  install_stop_handlers();
  try {
    const Args a = parse(argc, argv);
    if (a.command.empty() || a.command == "help") return usage();
    auto bus = spy::CycloneBus::create(domain_of(a));
    if (!bus) {
      std::fprintf(stderr, "nadine spy: %s\n", bus.error().message.c_str());
      return 1;
    }
    if (a.command == "list") return cmd_list(a, **bus);
    if (a.command == "echo") return cmd_echo(a, **bus);
    if (a.command == "hz") return cmd_hz(a, **bus);
    if (a.command == "record") return cmd_record(a, **bus);
    if (a.command == "replay") return cmd_replay(a, **bus);
    return usage();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "nadine spy: %s\n", e.what());
    return 2;
  }
}
