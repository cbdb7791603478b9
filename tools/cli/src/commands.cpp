#include "nadine/cli/commands.h"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>

#include <cstdio>
#include <iostream>
#include <map>
#include <mutex>
#include <random>
#include <sstream>

#include "nadine/cli/supervisor.h"
#include "nadine/common/clock.h"
#include "nadine/common/lifecycle.h"
#include "nadine/common/robot_config.h"
#include "nadine/common/user_id.h"
#include "nadine/dds/endpoint.h"

namespace nadine::cli {

using namespace std::chrono_literals;
namespace fs = std::filesystem;

namespace {

struct CommonArgs {
  std::string config_path;
  int domain = -1;
  std::string user = "u-guest";
  std::string name;
  std::vector<std::string> positional;
  std::map<std::string, std::string> flags;
};

CommonArgs parse(int argc, char** argv, const std::vector<std::string>& value_flags) {
  CommonArgs a;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw ConfigError(arg + " needs a value");
      return argv[++i];
    };
    if (arg == "--config") {
      a.config_path = value();
    } else if (arg == "--domain") {
      a.domain = std::stoi(value());
    } else if (arg == "--user") {
      a.user = value();
    } else if (arg == "--name") {
      a.name = value();
    } else if (std::find(value_flags.begin(), value_flags.end(), arg) != value_flags.end()) {
      a.flags[arg] = value();
    } else if (arg.rfind("--", 0) == 0) {
      a.flags[arg] = "1";
    } else {
      a.positional.push_back(arg);
    }
  }
  if (!fits_user_id(a.user)) {
    throw ConfigError("--user: user ids are at most " + std::to_string(kMaxUserIdBytes) + " bytes");
  }
  return a;
}

std::shared_ptr<dds::Participant> participant_for(const CommonArgs& args, const std::string& name) {
  const std::string path = resolve_config_path(args.config_path);
  ConfigNode root = load_robot_config(path);
  const RobotConfig robot = read_robot_config(root.child("robot"));
  const int domain = args.domain >= 0 ? args.domain : dds::resolve_domain_id(robot.domain);
  auto p = dds::Participant::create(domain, name);
  if (!p) throw std::runtime_error(p.error().describe());
  return p.value();
}

std::string new_id(const std::string& prefix) {
  static std::mt19937_64 rng(static_cast<std::uint64_t>(wall_clock_now()) ^ static_cast<std::uint64_t>(getpid()));
  std::ostringstream s;
  s << prefix << std::hex << (rng() & 0xffffffffffULL);
  return s.str();
}

nadine::Utterance make_utterance(const std::string& user, const std::string& text) {
  nadine::Utterance u;
  u.utterance_id(new_id("utt-"));
  u.user_id(user);
  u.text(text);
  u.confidence(1.0f);
  const Nanos now = SystemClock::instance().now();
  u.start(now);
  u.end(now);
  u.is_final(true);
  u.stamp(now);
  return u;
}

nadine::UserState make_presence(const std::string& user, const std::string& name, bool present) {
  nadine::UserState s;
  s.user_id(user);
  s.present(present);
  s.name(name);
  s.is_active_user(present);
  s.emotion("neutral");
  s.last_seen(wall_clock_now());
  s.stamp(SystemClock::instance().now());
  return s;
}

void print_response(const nadine::RobotResponse& r) {
  std::printf("\033[1mrobot:\033[0m %s", r.text().c_str());
  if (r.is_last_segment()) {
    std::printf("  \033[2m[%s %.2f | %s", r.appraisal().emotion().c_str(), r.appraisal().intensity(),
                r.category().c_str());
    for (const auto& t : r.tool_calls()) std::printf(" | tool %s%s", t.name().c_str(), t.error().empty() ? "" : (" (" + t.error() + ")").c_str());
    std::printf(" | %.0f ms]\033[0m", r.timings().total_ms());
  }
  std::printf("\n");
  std::fflush(stdout);
}

}  // namespace

// ------------------------------------------------------------------------------------------ up

// The knowledge base at start: `nadine-memory --server ADDR ingest DIR`, retried until the
// memory store answers. Idempotent: the store keeps a sha256 per document name and skips a
// document whose text is unchanged, so a restart re-sends but re-ingests nothing.
class KnowledgeLoader {
 public:
  KnowledgeLoader(std::vector<std::string> argv, std::chrono::seconds give_up_after)
      : argv_(std::move(argv)), give_up_at_(std::chrono::steady_clock::now() + give_up_after) {}

  // One step from the supervisor's loop: starts an attempt, or reaps one that ended.
  void poll() {
    if (done_) return;
    if (pid_ > 0) {
      int status = 0;
      if (waitpid(pid_, &status, WNOHANG) != pid_) return;
      pid_ = 0;
      const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
      std::string out = read_all();
      while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
      // Progress lines first, the summary ("2 documents, 2 chunks") or the error last.
      if (const auto cut = out.find_last_of("\r\n"); cut != std::string::npos) out = out.substr(cut + 1);
      if (ok) {
        std::cout << "knowledge: " << argv_.back() << ": " << out << std::endl;
        done_ = true;
        return;
      }
      if (std::chrono::steady_clock::now() >= give_up_at_) {
        std::cout << "knowledge: not loaded (" << argv_.back() << "): " << out << std::endl;
        done_ = true;
        return;
      }
      next_try_ = std::chrono::steady_clock::now() + 500ms;
      return;
    }
    if (std::chrono::steady_clock::now() < next_try_) return;
    start();
  }
  ~KnowledgeLoader() {
    if (pid_ > 0) {
      kill(pid_, SIGTERM);
      waitpid(pid_, nullptr, 0);
    }
    if (out_fd_ >= 0) close(out_fd_);
  }

 private:
  void start() {
    if (out_fd_ >= 0) close(out_fd_);
    out_fd_ = -1;
    // Output to a temporary file read after the attempt: no pipe to drain while it runs.
    char name[] = "/tmp/nadine-up-knowledge-XXXXXX";
    out_fd_ = mkstemp(name);
    if (out_fd_ < 0) {
      done_ = true;
      return;
    }
    unlink(name);
    const pid_t pid = fork();
    if (pid == 0) {
      dup2(out_fd_, STDOUT_FILENO);
      dup2(out_fd_, STDERR_FILENO);
      std::vector<char*> cargv;
      for (auto& a : argv_) cargv.push_back(a.data());
      cargv.push_back(nullptr);
      execv(cargv[0], cargv.data());
      _exit(127);
    }
    if (pid < 0) {
      done_ = true;
      return;
    }
    pid_ = pid;
  }
  std::string read_all() {
    std::string out;
    if (out_fd_ < 0) return out;
    lseek(out_fd_, 0, SEEK_SET);
    char buf[4096];
    for (ssize_t n; (n = read(out_fd_, buf, sizeof buf)) > 0;) out.append(buf, static_cast<std::size_t>(n));
    return out;
  }

  std::vector<std::string> argv_;
  std::chrono::steady_clock::time_point give_up_at_;
  std::chrono::steady_clock::time_point next_try_{};
  pid_t pid_ = 0;
  int out_fd_ = -1;
  bool done_ = false;
};

int command_up(int argc, char** argv, const fs::path& bin_dir) {
  CommonArgs args = parse(argc, argv, {"--only", "--keystore", "--knowledge"});
  // --keystore DIR: DDS Security and gRPC TLS for every child (they inherit NADINE_KEYSTORE).
  if (args.flags.count("--keystore")) setenv("NADINE_KEYSTORE", fs::absolute(args.flags["--keystore"]).c_str(), 1);
  const std::string path = resolve_config_path(args.config_path);
  ConfigNode root = load_robot_config(path);
  ConfigNode section = root.child("services");
  int grace_ms = 5000;
  section.get("grace_ms", grace_ms, 100, 60000);
  // The knowledge base loaded into memory-store once it is up: `services.knowledge` (a folder or
  // a file; relative to the config file; default `knowledge` beside it, i.e. configs/knowledge/),
  // `--knowledge PATH` overrides, `--no-knowledge` skips.
  std::string knowledge = "knowledge";
  section.get("knowledge", knowledge);
  if (args.flags.count("--knowledge")) knowledge = args.flags["--knowledge"];
  fs::path knowledge_path = knowledge;
  if (knowledge_path.is_relative() && !args.flags.count("--knowledge"))
    knowledge_path = fs::absolute(path).parent_path() / knowledge_path;
  std::string memory_listen = "127.0.0.1:50053";
  root.child("memory").get("listen", memory_listen);
  std::vector<ChildSpec> children;
  std::vector<std::string> only;
  if (args.flags.count("--only")) {
    std::stringstream s(args.flags["--only"]);
    for (std::string item; std::getline(s, item, ',');) only.push_back(item);
  }
  for (ConfigNode item : section.items("launch")) {
    ChildSpec spec;
    std::vector<std::string> extra;
    if (item.yaml().IsScalar()) {
      spec.name = item.yaml().as<std::string>();
    } else {
      item.require("name", spec.name);
      item.get("args", extra);
      item.get("restart", spec.restart);
      item.finish();
    }
    if (!only.empty() && std::find(only.begin(), only.end(), spec.name) == only.end()) continue;
    const fs::path exe = bin_dir / spec.name;
    if (!fs::exists(exe)) {
      std::fprintf(stderr, "nadine up: %s is not built yet, skipped\n", spec.name.c_str());
      continue;
    }
    spec.argv = {exe.string(), "--config", fs::absolute(path).string()};
    if (args.domain >= 0) spec.argv.insert(spec.argv.end(), {"--domain", std::to_string(args.domain)});
    spec.argv.insert(spec.argv.end(), extra.begin(), extra.end());
    children.push_back(std::move(spec));
  }
  section.finish();
  if (children.empty()) {
    std::fprintf(stderr, "nadine up: nothing to launch (services.launch in %s)\n", path.c_str());
    return 1;
  }
  install_stop_handlers();
  SupervisorOptions options;
  options.grace = std::chrono::milliseconds(grace_ms);
  options.color = isatty(STDOUT_FILENO);
  const bool memory_launched = std::any_of(children.begin(), children.end(), [](const ChildSpec& c) { return c.name == "memory-store"; });
  std::unique_ptr<KnowledgeLoader> loader;
  if (memory_launched && !args.flags.count("--no-knowledge") && fs::exists(bin_dir / "nadine-memory")) {
    if (fs::exists(knowledge_path)) {
      loader = std::make_unique<KnowledgeLoader>(
          std::vector<std::string>{(bin_dir / "nadine-memory").string(), "--server", memory_listen, "ingest",
                                   fs::absolute(knowledge_path).string()},
          std::chrono::seconds(60));
    } else if (knowledge != "knowledge" || args.flags.count("--knowledge")) {
      std::fprintf(stderr, "nadine up: services.knowledge: %s does not exist, no knowledge loaded\n", knowledge_path.c_str());
    }
  }
  Supervisor supervisor(std::move(children), options, std::cout);
  supervisor.start_all();
  while (!stop_requested()) {
    supervisor.poll(100ms);
    if (loader) loader->poll();
  }
  loader.reset();
  std::cout << "stopping all services\n";
  supervisor.stop_all();
  return 0;
}

// -------------------------------------------------------------------------------------- status

int command_status(int argc, char** argv) {
  CommonArgs args = parse(argc, argv, {"--wait-ms"});
  const int wait_ms = args.flags.count("--wait-ms") ? std::stoi(args.flags["--wait-ms"]) : 1500;
  auto participant = participant_for(args, "nadine-status");
  auto sub = dds::Subscriber<nadine::Heartbeat>::create(participant, dds::topics::kHeartbeat).value();
  std::map<std::string, nadine::Heartbeat> latest;
  // A newcomer learns of some participants only at their next periodic announcement (1 s in the
  // loopback profile; Fast DDS 2.9 loses most replies to its first one): listen at least --wait-ms,
  // then until no new service has appeared for a second (heartbeats come at 2 Hz), at most 5 s longer.
  const auto start = std::chrono::steady_clock::now();
  const auto min_end = start + std::chrono::milliseconds(wait_ms);
  const auto max_end = min_end + 5s;
  auto last_new = start;
  // --verbose: the discovery timeline on stderr (when each writer matched, when each service's
  // first beat arrived), to tell a participant not discovered from a writer that sends nothing.
  const bool verbose = args.flags.count("--verbose") > 0;
  int matched = -1;
  while (true) {
    const auto now = std::chrono::steady_clock::now();
    if (now >= max_end || (now >= min_end && now - last_new >= 1s)) break;
    auto hb = sub->wait_next(50ms);
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (verbose && sub->matched() != matched) {
      matched = sub->matched();
      std::fprintf(stderr, "%6.3f s  %d heartbeat writers matched\n", t, matched);
    }
    if (!hb) continue;
    if (verbose && !latest.count(hb->service().to_string())) {
      std::fprintf(stderr, "%6.3f s  first beat from %s\n", t, hb->service().c_str());
    }
    if (!latest.count(hb->service().to_string())) last_new = std::chrono::steady_clock::now();
    latest[hb->service().to_string()] = *hb;
  }
  if (latest.empty()) {
    std::printf("no service is running on domain %d\n", participant->domain_id());
    return 1;
  }
  const Nanos now = wall_clock_now();
  std::printf("%-18s %-8s %-16s %-12s %-10s %s\n", "SERVICE", "PID", "HOST", "STATE", "UPTIME", "LAST BEAT");
  int alive = 0;
  for (const auto& [name, hb] : latest) {
    const double age = to_seconds(now - hb.stamp());
    const bool fresh = age < 1.5 && hb.state() != static_cast<uint8_t>(LifecycleState::kFinalized);
    alive += fresh ? 1 : 0;
    char uptime[32];
    const long secs = static_cast<long>(to_seconds(now - hb.started_unix_ns()));
    std::snprintf(uptime, sizeof(uptime), "%ldm%02lds", secs / 60, secs % 60);
    std::printf("%-18s %-8u %-16s %-12s %-10s %.1fs ago%s\n", name.c_str(), hb.pid(), hb.host().c_str(),
                to_string(static_cast<LifecycleState>(hb.state())), uptime, age, fresh ? "" : "  (not alive)");
  }
  std::printf("%d of %zu alive\n", alive, latest.size());
  return alive == static_cast<int>(latest.size()) ? 0 : 1;
}

// ---------------------------------------------------------------------------------------- chat

int command_chat(int argc, char** argv) {
  CommonArgs args = parse(argc, argv, {});
  auto participant = participant_for(args, "nadine-chat");
  auto utterances = dds::Publisher<nadine::Utterance>::create(participant, dds::topics::kUtterance).value();
  auto presence = dds::Publisher<nadine::UserState>::create(participant, dds::topics::kUserState).value();
  std::mutex print_mutex;
  auto responses = dds::Subscriber<nadine::RobotResponse>::create(
                       participant, dds::topics::kRobotResponse,
                       [&](const nadine::RobotResponse& r) {
                         if (r.user_id().to_string() != args.user) return;
                         std::lock_guard lock(print_mutex);
                         print_response(r);
                       })
                       .value();
  std::string last_mood;
  auto affect = dds::Subscriber<nadine::AffectState>::create(
                    participant, dds::topics::kAffectState,
                    [&](const nadine::AffectState& s) {
                      const std::string mood = s.mood().strength().to_string() + " " + s.mood().octant().to_string();
                      std::lock_guard lock(print_mutex);
                      if (mood == last_mood) return;
                      last_mood = mood;
                      std::printf("\033[2m(mood: %s; emotion: %s %.2f)\033[0m\n", mood.c_str(), s.emotion().label().c_str(),
                                  s.emotion().intensity());
                      std::fflush(stdout);
                    })
                    .value();
  presence->write(make_presence(args.user, args.name, true));
  if (!utterances->wait_for_matched(1, 3s)) {
    std::fprintf(stderr, "(no agent is listening yet on domain %d; lines are sent anyway)\n", participant->domain_id());
  }
  std::fprintf(stderr, "You are %s. Type a line and press Enter; Ctrl-D ends.\n", args.user.c_str());
  for (std::string line; std::getline(std::cin, line);) {
    if (line.empty()) continue;
    utterances->write(make_utterance(args.user, line));
  }
  presence->write(make_presence(args.user, args.name, false));
  utterances->wait_for_acknowledgments(1s);
  presence->wait_for_acknowledgments(1s);
  std::this_thread::sleep_for(1500ms);  // let the last reply arrive before the terminal returns
  return 0;
}

// ----------------------------------------------------------------------------------------- say

int command_say(int argc, char** argv) {
  CommonArgs args = parse(argc, argv, {"--wait-ms"});
  if (args.positional.empty()) {
    std::fprintf(stderr, "usage: nadine say TEXT [--user ID] [--wait-ms N]\n");
    return 2;
  }
  std::string text;
  for (const auto& p : args.positional) text += (text.empty() ? "" : " ") + p;
  const int wait_ms = args.flags.count("--wait-ms") ? std::stoi(args.flags["--wait-ms"]) : 15000;
  auto participant = participant_for(args, "nadine-say");
  auto utterances = dds::Publisher<nadine::Utterance>::create(participant, dds::topics::kUtterance).value();
  auto responses = dds::Subscriber<nadine::RobotResponse>::create(participant, dds::topics::kRobotResponse).value();
  if (!utterances->wait_for_matched(1, 5s)) {
    std::fprintf(stderr, "nadine say: no agent is listening on domain %d\n", participant->domain_id());
    return 1;
  }
  responses->wait_for_matched(1, 2s);
  const nadine::Utterance u = make_utterance(args.user, text);
  utterances->write(u);
  const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(wait_ms);
  while (std::chrono::steady_clock::now() < end) {
    auto r = responses->wait_next(100ms);
    if (!r || r->utterance_id() != u.utterance_id()) continue;
    print_response(*r);
    if (r->is_last_segment()) return 0;
  }
  std::fprintf(stderr, "nadine say: no complete answer within %d ms\n", wait_ms);
  return 1;
}

}  // namespace nadine::cli
