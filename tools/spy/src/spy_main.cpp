// nadine-spy (run as `nadine spy ...`): list | echo TOPIC | hz TOPIC | record FILE | replay FILE |
// info FILE | foxglove. Built on Cyclone DDS while the services use Fast DDS: every trace crosses
// vendors. Recordings are MCAP (chosen by --format mcap or a .mcap name) or JSON lines.
#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <ctime>
#include <functional>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

#include "nadine/common/clock.h"
#include "nadine/common/lifecycle.h"
#include "nadine/common/robot_config.h"
#include "nadine/dds/environment.h"
#include "nadine/dds/topics.h"
#include "nadine/recording/json_lines.h"
#include "nadine/recording/mcap.h"
#include "nadine/security/keystore.h"
#include "nadine/spy/cyclone_bus.h"
#include "nadine/spy/cyclone_security.h"
#include "nadine/spy/foxglove_server.h"
#include "nadine/spy/foxglove_views.h"
#include "nadine/spy/mcap_recorder.h"
#include "nadine/spy/rate_meter.h"
#include "nadine/spy/replay.h"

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
                                                    "--topics", "--wait-ms", "--format", "--host", "--port",
                                                    "--compression", "--listen", "--keystore", "--window"};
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
               "usage: nadine spy list [--wait-ms N] [--window S] [--no-rates]   (measured rates: first second skipped, then S (2) s)\n"
               "       nadine spy echo TOPIC [--count N] [--full]\n"
               "       nadine spy hz TOPIC [--duration S] [--window S]   (first second skipped; rate over the last S (5) s)\n"
               "       nadine spy record FILE [--format mcap|jsonl] [--compression zstd|lz4|none] [--duration S] [--topics a,b]\n"
               "                [--video] [--no-views]\n"
               "                (MCAP when FILE ends in .mcap or --format mcap; JSON lines otherwise)\n"
               "       nadine spy replay FILE [--rate R] [--wait-ms N] [--force]\n"
               "       nadine spy info FILE.mcap [--verify]\n"
               "       nadine spy foxglove [--listen 127.0.0.1:8765] [--topics a,b]   (--host H / --port P: its parts)\n"
               "       (all take --domain N / --config FILE, and --keystore DIR as NADINE_KEYSTORE)\n");
  return 2;
}

// The measurement window of hz and list (--window S); the first second is never counted.
spy::RateMeterOptions rate_options(const Args& a, double default_window_s) {
  spy::RateMeterOptions o;
  const std::string text = a.get("--window", std::to_string(default_window_s));
  char* end = nullptr;
  const double window = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || *end != '\0' || !(window > 0) || window > 3600)
    throw std::invalid_argument("--window is seconds, > 0 and at most 3600 (not '" + text + "')");
  o.window = static_cast<Nanos>(window * 1e9);
  return o;
}

// Discovery, then the measured rate of every topic that has writers: each is subscribed, its
// first second is skipped and the rate taken over --window (2 s).
int cmd_list(const Args& a, spy::CycloneBus& bus) {
  const spy::RateMeterOptions options = rate_options(a, 2.0);
  const auto endpoints = bus.discover(std::chrono::milliseconds(std::stoi(a.get("--wait-ms", "1500"))));
  std::map<std::string, std::pair<int, int>> counts;  // topic -> writers, readers
  std::map<std::string, std::string> types;
  for (const auto& e : endpoints) {
    if (e.topic.rfind("DCPS", 0) == 0) continue;
    auto& c = counts[e.topic];
    (e.writer ? c.first : c.second)++;
    types[e.topic] = e.type_name;
  }
  std::map<std::string, std::unique_ptr<spy::RateMeter>> meters;
  // --no-rates: discovery only, no reader of the spy's own (nothing on the domain changes).
  for (const auto& [topic, c] : counts) {
    if (a.has("--no-rates") || c.first == 0 || dds::find_topic(topic) == nullptr) continue;
    auto meter = std::make_unique<spy::RateMeter>(SystemClock::instance(), options);
    spy::RateMeter* raw = meter.get();
    if (auto s = bus.subscribe(topic, [raw](const spy::ReceivedSample&) { raw->on_sample(); }, spy::Delivery::kCdr); !s) {
      std::fprintf(stderr, "nadine spy: %s: %s\n", topic.c_str(), s.error().message.c_str());
      continue;
    }
    meters[topic] = std::move(meter);
  }
  if (!meters.empty()) {
    std::fprintf(stderr, "measuring %zu topics with writers for %.0f s (the first second is not counted)...\n",
                 meters.size(), to_seconds(options.warmup + options.window));
    wait_for_stop(std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::nanoseconds(options.warmup + options.window)));
  }
  bus.stop_reading();
  auto measured = [&](const std::string& topic) -> std::string {
    const auto m = meters.find(topic);
    return m == meters.end() ? "-" : spy::format_rate(m->second->read());
  };
  std::printf("%-28s %-24s %7s %7s  %-12s %s\n", "TOPIC", "TYPE", "WRITERS", "READERS", "RATE", "NOMINAL");
  for (const dds::TopicSpec* spec : dds::all_topics()) {
    const std::string name(spec->name);
    const auto c = counts[name];
    std::printf("%-28s %-24s %7d %7d  %-12s %s\n", name.c_str(), std::string(spec->type_name).c_str(), c.first,
                c.second, measured(name).c_str(), std::string(spec->rate).c_str());
    counts.erase(name);
  }
  for (const auto& [topic, c] : counts) {
    std::printf("%-28s %-24s %7d %7d  %-12s (not in the topic table)\n", topic.c_str(), types[topic].c_str(), c.first,
                c.second, "-");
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

// Prints the measured rate every second: over the last --window (5 s), from receive-time
// intervals, after skipping the first second after the first sample (history and start-up bursts).
int cmd_hz(const Args& a, spy::CycloneBus& bus) {
  if (a.positional.empty()) return usage();
  const std::string& topic = a.positional[0];
  spy::RateMeter meter(SystemClock::instance(), rate_options(a, 5.0));
  auto status = bus.subscribe(topic, [&](const spy::ReceivedSample&) { meter.on_sample(); }, spy::Delivery::kCdr);
  if (!status) {
    std::fprintf(stderr, "nadine spy: %s\n", status.error().message.c_str());
    return 1;
  }
  const double duration = std::stod(a.get("--duration", "0"));
  const auto start = std::chrono::steady_clock::now();
  while (!stop_requested()) {
    wait_for_stop(1s);
    const spy::RateReading r = meter.read();
    if (!r.any) {
      std::printf("%s: no samples yet\n", topic.c_str());
    } else if (r.warming_up) {
      std::printf("%s: warming up (the first second after the first sample is not counted)\n", topic.c_str());
    } else if (!r.hz) {
      std::printf("%s: %s (%zu samples in the last %.1f s)\n", topic.c_str(), spy::format_rate(r).c_str(), r.samples,
                  r.window_s);
    } else {
      std::printf("%s: %s (min %.3f s, max %.3f s, std dev %.3f s; %zu samples over %.2f s; %llu of the first second not counted)\n",
                  topic.c_str(), spy::format_rate(r).c_str(), r.min_interval_s, r.max_interval_s, r.stddev_interval_s,
                  r.samples, r.span_s, static_cast<unsigned long long>(r.not_counted));
    }
    std::fflush(stdout);
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (duration > 0 && elapsed >= duration) break;
  }
  bus.stop_reading();
  return 0;
}

std::vector<std::string> chosen_topics(const Args& a, bool video_by_default) {
  std::vector<std::string> topics;
  if (a.has("--topics")) {
    std::stringstream s(a.get("--topics", ""));
    for (std::string t; std::getline(s, t, ',');) {
      if (!t.empty()) topics.push_back(t);
    }
    return topics;
  }
  for (const dds::TopicSpec* spec : dds::all_topics()) {
    // Raw video is large; it is recorded only when asked for.
    if (spec->name == dds::topics::kVideoFrame.name && !video_by_default && !a.has("--video")) continue;
    topics.emplace_back(spec->name);
  }
  return topics;
}

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// Waits for Ctrl-C / SIGTERM or --duration; `tick` runs every 100 ms (flushing a recording).
void run_until_stopped(const Args& a, const std::function<void()>& tick) {
  const double duration = std::stod(a.get("--duration", "0"));
  const auto start = std::chrono::steady_clock::now();
  while (!stop_requested()) {
    wait_for_stop(100ms);
    tick();
    if (duration > 0 && std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() >= duration) break;
  }
}

int cmd_record_mcap(const Args& a, spy::CycloneBus& bus, int domain, const std::vector<std::string>& topics) {
  const std::string& path = a.positional[0];
  spy::McapRecorderOptions options;
  options.views = !a.has("--no-views");
  const std::string compression = a.get("--compression", "zstd");
  const auto chosen = recording::mcap::parse_compression(compression);
  if (!chosen) {
    std::fprintf(stderr, "nadine spy: --compression is zstd, lz4 or none, not %s\n", compression.c_str());
    return 2;
  }
  options.writer.compression = *chosen;
  std::string topic_list;
  for (const auto& t : topics) topic_list += (topic_list.empty() ? "" : ",") + t;
  options.metadata = {{"domain", std::to_string(domain)},
                      {"recorder", "nadine spy record"},
                      {"started_unix_ns", std::to_string(wall_clock_now())},
                      {"topics", topic_list}};
  auto recorder = spy::McapRecorder::open(path, topics, options);
  if (!recorder) {
    std::fprintf(stderr, "nadine spy: %s\n", recorder.error().message.c_str());
    return 1;
  }
  spy::McapRecorder& rec = **recorder;
  std::atomic<long> failures{0};
  std::string first_failure;
  std::mutex failure_mutex;
  for (const auto& t : topics) {
    auto status = bus.subscribe(
        t,
        [&](const spy::ReceivedSample& s) {
          if (auto w = rec.write(s); !w && failures++ == 0) {
            std::lock_guard lock(failure_mutex);
            first_failure = w.error().message;
          }
        },
        rec.delivery_for(t));
    if (!status) {
      std::fprintf(stderr, "nadine spy: %s\n", status.error().message.c_str());
      return 1;
    }
  }
  std::fprintf(stderr, "recording %zu topics to %s (MCAP, %s chunks); Ctrl-C stops\n", topics.size(), path.c_str(),
               compression.c_str());
  auto last_flush = std::chrono::steady_clock::now();
  run_until_stopped(a, [&] {
    // A chunk at least every second: a crash loses one second, not a megabyte.
    if (std::chrono::steady_clock::now() - last_flush >= 1s) {
      (void)rec.flush();
      last_flush = std::chrono::steady_clock::now();
    }
  });
  bus.stop_reading();  // what was received goes into the file before it is closed
  const Status closed = rec.close();
  std::fprintf(stderr, "recorded %ld samples, %llu bytes\n", rec.count(), static_cast<unsigned long long>(rec.bytes()));
  if (failures > 0) {
    std::lock_guard lock(failure_mutex);
    std::fprintf(stderr, "nadine spy: %ld samples not written: %s\n", failures.load(), first_failure.c_str());
    return 1;
  }
  if (!closed) {
    std::fprintf(stderr, "nadine spy: %s\n", closed.error().message.c_str());
    return 1;
  }
  return 0;
}

int cmd_record(const Args& a, spy::CycloneBus& bus, int domain) {
  if (a.positional.empty()) return usage();
  const std::string& path = a.positional[0];
  const std::string format = a.get("--format", ends_with(path, ".mcap") ? "mcap" : "jsonl");
  if (format != "mcap" && format != "jsonl") {
    std::fprintf(stderr, "nadine spy: --format is mcap or jsonl, not %s\n", format.c_str());
    return 2;
  }
  const std::vector<std::string> topics = chosen_topics(a, false);
  for (const auto& t : topics) {
    if (dds::find_topic(t) == nullptr) {
      std::fprintf(stderr, "nadine spy: unknown topic %s (see: nadine spy list)\n", t.c_str());
      return 2;
    }
  }
  if (format == "mcap") return cmd_record_mcap(a, bus, domain, topics);
  if (a.has("--compression")) {
    std::fprintf(stderr, "nadine spy: --compression is for MCAP recordings (JSON lines are not compressed)\n");
    return 2;
  }
  recording::JsonLinesWriter writer(path, topics);
  if (!writer.ok()) {
    std::fprintf(stderr, "nadine spy: cannot write %s\n", path.c_str());
    return 1;
  }
  for (const auto& t : topics) {
    auto status = bus.subscribe(t, [&](const spy::ReceivedSample& s) { writer.write({s.topic, s.sample, s.received_ns, s.source_ns}); });
    if (!status) {
      std::fprintf(stderr, "nadine spy: %s\n", status.error().message.c_str());
      return 1;
    }
  }
  std::fprintf(stderr, "recording %zu topics to %s; Ctrl-C stops\n", topics.size(), path.c_str());
  run_until_stopped(a, [] {});
  bus.stop_reading();
  std::fprintf(stderr, "recorded %ld samples\n", writer.count());
  return 0;
}

void sleep_on_system_clock(Nanos until) {
  while (!stop_requested() && SystemClock::instance().now() < until)
    std::this_thread::sleep_for(std::chrono::nanoseconds(std::min<Nanos>(until - SystemClock::instance().now(), millis(20))));
}

// The guard of `replay`: a recording mixed into a live robot (animation frames into the servos)
// needs --force.
bool refuse_live_domain(const Args& a, spy::CycloneBus& bus, const std::vector<std::string>& topics) {
  if (a.has("--force")) return false;
  const auto live = spy::live_writers(bus, topics, std::chrono::milliseconds(std::stoi(a.get("--wait-ms", "1000"))));
  if (live.empty()) return false;
  std::string list;
  for (const auto& t : live) list += (list.empty() ? "" : ", ") + t;
  std::fprintf(stderr,
               "nadine spy: the domain has live writers of %s; replaying would mix the recording with them.\n"
               "            Stop them, choose another --domain, or pass --force.\n",
               list.c_str());
  return true;
}

int cmd_replay(const Args& a, spy::CycloneBus& bus) {
  if (a.positional.empty()) return usage();
  const std::string& path = a.positional[0];
  const double rate = std::stod(a.get("--rate", "1"));
  if (!(rate > 0)) {
    std::fprintf(stderr, "nadine spy: --rate must be > 0\n");
    return 2;
  }
  const auto wait = std::chrono::milliseconds(std::stoi(a.get("--wait-ms", "1000")));
  if (spy::is_mcap_file(path)) {
    auto reader = recording::mcap::Reader::open(path);
    if (!reader) {
      std::fprintf(stderr, "nadine spy: %s\n", reader.error().message.c_str());
      return 1;
    }
    for (const auto& w : (*reader)->summary().warnings) std::fprintf(stderr, "nadine spy: %s: %s\n", path.c_str(), w.c_str());
    if (refuse_live_domain(a, bus, spy::replayable_topics((*reader)->summary()))) return 3;
    spy::ReplayPacing pacing;
    pacing.rate = rate;
    pacing.match_wait = wait;
    pacing.sleep_until = sleep_on_system_clock;
    auto result = spy::replay_mcap(**reader, bus, pacing);
    if (!result) {
      std::fprintf(stderr, "nadine spy: %s\n", result.error().message.c_str());
      return 1;
    }
    std::fprintf(stderr, "replayed %ld samples (%ld refused, %ld on view channels skipped)\n", result->sent, result->failed,
                 result->skipped);
    if (result->failed > 0) std::fprintf(stderr, "nadine spy: %s\n", result->last_error.c_str());
    return result->failed == 0 ? 0 : 1;
  }
  auto recording = recording::read_json_lines(path);
  if (!recording) {
    std::fprintf(stderr, "nadine spy: %s\n", recording.error().message.c_str());
    return 1;
  }
  std::vector<std::string> topics;
  for (const auto& s : recording->samples) {
    if (std::find(topics.begin(), topics.end(), s.topic) == topics.end()) topics.push_back(s.topic);
  }
  if (refuse_live_domain(a, bus, topics)) return 3;
  const long sent = spy::replay(*recording, bus, rate, wait, SystemClock::instance(), sleep_on_system_clock);
  std::fprintf(stderr, "replayed %ld of %zu samples\n", sent, recording->samples.size());
  return sent == static_cast<long>(recording->samples.size()) ? 0 : 1;
}

std::string format_unix(std::uint64_t ns) {
  const std::time_t secs = static_cast<std::time_t>(ns / 1'000'000'000ULL);
  std::tm tm{};
  gmtime_r(&secs, &tm);
  char buf[64];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%S", &tm);
  char out[96];
  std::snprintf(out, sizeof out, "%s.%03llu UTC", buf, static_cast<unsigned long long>((ns / 1'000'000ULL) % 1000));
  return out;
}

// Needs no DDS: reads the summary (or scans a recording that was not closed).
int cmd_info(const Args& a) {
  if (a.positional.empty()) return usage();
  const std::string& path = a.positional[0];
  auto reader = recording::mcap::Reader::open(path);
  if (!reader) {
    std::fprintf(stderr, "nadine spy: %s\n", reader.error().message.c_str());
    return 1;
  }
  const auto& summary = (*reader)->summary();
  const auto& stats = *summary.statistics;
  std::printf("file:      %s\n", path.c_str());
  std::printf("size:      %.2f MB (%llu bytes)\n", static_cast<double>(summary.file_size) / 1e6,
              static_cast<unsigned long long>(summary.file_size));
  std::printf("library:   %s%s\n", summary.library.c_str(), summary.indexed ? "" : " (no summary: scanned)");
  for (const auto& w : summary.warnings) std::printf("warning:   %s\n", w.c_str());
  if (stats.message_count > 0) {
    const double seconds = static_cast<double>(stats.message_end_time - stats.message_start_time) / 1e9;
    std::printf("start:     %s\nend:       %s\nduration:  %.3f s\n", format_unix(stats.message_start_time).c_str(),
                format_unix(stats.message_end_time).c_str(), seconds);
  }
  std::printf("messages:  %llu in %u chunks\n", static_cast<unsigned long long>(stats.message_count), stats.chunk_count);
  std::set<std::string> compressions;
  for (const auto& ci : summary.chunk_indexes) compressions.insert(ci.compression.empty() ? "none" : ci.compression);
  std::string cs;
  for (const auto& c : compressions) cs += (cs.empty() ? "" : ", ") + c;
  if (!cs.empty()) std::printf("compression: %s\n", cs.c_str());
  std::printf("channels:\n");
  std::printf("  %3s  %-34s %8s  %-5s  %-10s %s\n", "ID", "TOPIC", "MESSAGES", "ENC", "SCHEMA ENC", "SCHEMA");
  for (const auto& [id, ch] : summary.channels) {
    const auto count = stats.channel_message_counts.count(id) ? stats.channel_message_counts.at(id) : 0;
    const auto schema = summary.schemas.find(ch.schema_id);
    std::printf("  %3u  %-34s %8llu  %-5s  %-10s %s\n", id, ch.topic.c_str(), static_cast<unsigned long long>(count),
                ch.message_encoding.c_str(), schema == summary.schemas.end() ? "-" : schema->second.encoding.c_str(),
                schema == summary.schemas.end() ? "-" : schema->second.name.c_str());
  }
  for (const auto& [name, values] : summary.metadata) {
    std::printf("metadata %s:", name.c_str());
    for (const auto& [k, v] : values) std::printf(" %s=%s", k.c_str(), v.c_str());
    std::printf("\n");
  }
  if (a.has("--verify")) {
    if (auto v = (*reader)->verify(); !v) {
      std::printf("verify:    FAILED: %s\n", v.error().message.c_str());
      return 1;
    }
    std::printf("verify:    data section and chunk CRCs match\n");
  }
  return 0;
}

// Where the bridge listens: --listen HOST:PORT ([::1]:PORT for IPv6), or its parts --host and
// --port; `flag` is the one that named the host, for the messages.
struct ListenAddress {
  std::string host = "127.0.0.1";
  int port = 8765;
  std::string flag = "--listen";
  std::string text() const { return host.find(':') != std::string::npos ? "[" + host + "]:" + std::to_string(port) : host + ":" + std::to_string(port); }
};

std::optional<ListenAddress> listen_address(const Args& a) {
  ListenAddress l;
  if (a.has("--listen")) {
    const std::string v = a.get("--listen", "");
    std::string host, port;
    if (!v.empty() && v.front() == '[') {
      const auto close = v.find("]:");
      if (close == std::string::npos) return std::nullopt;
      host = v.substr(1, close - 1);
      port = v.substr(close + 2);
    } else {
      const auto colon = v.rfind(':');
      if (colon == std::string::npos || v.find(':') != colon) return std::nullopt;
      host = v.substr(0, colon);
      port = v.substr(colon + 1);
    }
    if (host.empty() || port.empty() || port.find_first_not_of("0123456789") != std::string::npos || port.size() > 5)
      return std::nullopt;
    l.host = host;
    l.port = std::stoi(port);
  }
  if (a.has("--host")) {
    l.host = a.get("--host", l.host);
    l.flag = "--host";
  }
  if (a.has("--port")) {
    const std::string port = a.get("--port", "");
    if (port.empty() || port.find_first_not_of("0123456789") != std::string::npos || port.size() > 5) return std::nullopt;
    l.port = std::stoi(port);
  }
  if (l.host == "localhost") l.host = "127.0.0.1";
  if (l.port > 65535) return std::nullopt;
  return l;
}

bool is_loopback(const std::string& host) {
  unsigned b = 0, c = 0, d = 0;
  char tail = 0;
  return host == "::1" || std::sscanf(host.c_str(), "127.%u.%u.%u%c", &b, &c, &d, &tail) == 3;
}

// Before any DDS: where to listen, and whether that is allowed. Plaintext stays on loopback (the
// rule gRPC follows); other addresses need a keystore, whose identity the bridge then shows over
// wss:// (exit 2 otherwise, naming the flag).
std::optional<ListenAddress> foxglove_listen_or_refuse(const Args& a) {
  const auto listen = listen_address(a);
  if (!listen) {
    std::fprintf(stderr, "nadine spy: --listen is HOST:PORT (e.g. 127.0.0.1:8765, [::1]:8765; port 0 = any), --port 0..65535\n");
    return std::nullopt;
  }
  if (!is_loopback(listen->host) && !security::keystore_setting()) {
    std::fprintf(stderr,
                 "nadine spy: %s %s is not a loopback address, and the Foxglove bridge serves plaintext only on this\n"
                 "            host: give it a keystore (--keystore DIR or NADINE_KEYSTORE; nadine security init DIR) to\n"
                 "            serve wss://, or listen on 127.0.0.1 (and reach it with `ssh -L 8765:127.0.0.1:8765 robot`).\n",
                 listen->flag.c_str(), listen->flag == "--host" ? listen->host.c_str() : listen->text().c_str());
    return std::nullopt;
  }
  return listen;
}

// A live view for Foxglove: every topic of the table as its IDL type, plus the image views.
int cmd_foxglove(const Args& a, spy::CycloneBus& bus, const ListenAddress& listen) {
  const std::vector<std::string> topics = chosen_topics(a, true);
  const std::vector<spy::ChannelSpec> specs = spy::channels_for(topics);
  std::vector<spy::FoxgloveChannel> channels;
  std::map<std::string, std::uint32_t> channel_of_topic;
  for (std::size_t i = 0; i < specs.size(); ++i) {
    const auto& c = specs[i];
    channels.push_back({static_cast<std::uint32_t>(i + 1), c.topic, c.message_encoding, c.schema_name, c.schema_encoding, c.schema});
    channel_of_topic[c.topic] = static_cast<std::uint32_t>(i + 1);
  }
  spy::FoxgloveServerOptions options;
  options.host = listen.host;
  options.port = static_cast<std::uint16_t>(listen.port);
  // With a keystore: wss:// with the spy's certificate, and only clients with a certificate of the
  // robot's identity CA (mutual TLS, as every gRPC server): the bridge shows faces and voices.
  const auto identity = spy::spy_identity();
  if (identity) {
    options.tls_certificate_file = identity->certificate.string();
    options.tls_private_key_file = identity->private_key.string();
    options.tls_client_ca_file = identity->identity_ca.string();
  }
  std::string error;
  auto server = spy::FoxgloveServer::start(options, channels, error);
  if (!server) {
    std::fprintf(stderr, "nadine spy: %s\n", error.c_str());
    return 1;
  }
  // DDS readers are created when a client first asks for a topic (or one of its views), so an
  // idle bridge does not pull video through the spy.
  std::mutex subscribed_mutex;
  std::set<std::string> subscribed;
  spy::FoxgloveServer* raw = server.get();
  server->on_first_subscriber([&, raw](std::uint32_t channel_id) {
    const spy::ChannelSpec& spec = specs.at(channel_id - 1);
    std::lock_guard lock(subscribed_mutex);
    if (!subscribed.insert(spec.source_topic).second) return;
    const bool views = spy::has_views(spec.source_topic);
    auto status = bus.subscribe(
        spec.source_topic,
        [&, raw](const spy::ReceivedSample& s) {
          const auto t = static_cast<std::uint64_t>(s.received_unix_ns);
          raw->publish(channel_of_topic.at(s.topic), t, s.cdr);
          if (views) {
            for (const auto& v : spy::derive_views(s)) {
              auto found = channel_of_topic.find(v.topic);
              if (found != channel_of_topic.end()) raw->publish(found->second, t, v.json);
            }
          }
        },
        views ? spy::Delivery::kBoth : spy::Delivery::kCdr);
    if (!status) std::fprintf(stderr, "nadine spy: %s\n", status.error().message.c_str());
  });
  ListenAddress bound = listen;
  bound.port = server->port();
  std::printf("foxglove bridge on %s://%s (%zu channels); open it in Foxglove: Open connection → Foxglove WebSocket\n",
              server->tls() ? "wss" : "ws", bound.text().c_str(), channels.size());
  if (identity)
    std::printf("TLS: identity %s; clients need a certificate of the keystore's identity CA (%s)\n", identity->name.c_str(),
                identity->identity_ca.string().c_str());
  std::fflush(stdout);
  run_until_stopped(a, [] {});
  bus.stop_reading();
  server->stop();
  const auto stats = server->stats();
  std::fprintf(stderr, "served %llu clients (%llu refused), %llu frames sent, %llu dropped (slow clients)\n",
               static_cast<unsigned long long>(stats.clients), static_cast<unsigned long long>(stats.refused),
               static_cast<unsigned long long>(stats.frames_sent), static_cast<unsigned long long>(stats.frames_dropped));
  for (const auto& [reason, count] : stats.refusal_reasons)
    std::fprintf(stderr, "refused %llu: %s\n", static_cast<unsigned long long>(count), reason.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  dds::use_loopback_profiles_by_default();
  install_stop_handlers();
  try {
    const Args a = parse(argc, argv);
    if (a.command.empty() || a.command == "help" || a.has("--help")) return usage();
    if (a.command == "info") return cmd_info(a);
    // The keystore of this process (DDS Security for the spy's participant, wss:// for the bridge).
    if (a.has("--keystore")) setenv("NADINE_KEYSTORE", a.get("--keystore", "").c_str(), 1);
    std::optional<ListenAddress> listen;
    if (a.command == "foxglove" && !(listen = foxglove_listen_or_refuse(a))) return 2;
    const int domain = domain_of(a);
    auto bus = spy::CycloneBus::create(domain);
    if (!bus) {
      std::fprintf(stderr, "nadine spy: %s\n", bus.error().message.c_str());
      return 1;
    }
    if (a.command == "list") return cmd_list(a, **bus);
    if (a.command == "echo") return cmd_echo(a, **bus);
    if (a.command == "hz") return cmd_hz(a, **bus);
    if (a.command == "record") return cmd_record(a, **bus, domain);
    if (a.command == "foxglove") return cmd_foxglove(a, **bus, *listen);
    if (a.command == "replay") return cmd_replay(a, **bus);
    return usage();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "nadine spy: %s\n", e.what());
    return 2;
  }
}
