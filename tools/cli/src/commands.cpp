#include "nadine/cli/commands.h"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <csignal>

#include <condition_variable>
#include <cstdio>
#include <deque>
#include <iostream>
#include <map>
#include <mutex>
#include <random>
#include <set>
#include <thread>
#include <sstream>

#include "nadine/cli/agent_link.h"
#include "nadine/cli/launch_plan.h"
#include "nadine/cli/mesh_lock.h"
#include "nadine/cli/supervisor.h"
#include "nadine/common/clock.h"
#include "nadine/common/lifecycle.h"
#include "nadine/common/robot_config.h"
#include "nadine/dds/endpoint.h"

namespace nadine::cli {

using namespace std::chrono_literals;
namespace fs = std::filesystem;

namespace {

int domain_of(const CommonOptions& common, const RobotConfig& robot) {
  return common.domain ? *common.domain : dds::resolve_domain_id(robot.domain);
}

std::shared_ptr<dds::Participant> participant_for(const CommonOptions& common, const std::string& name) {
  const std::string path = resolve_config_path(common.config_path);
  ConfigNode root = load_robot_config(path);
  const RobotConfig robot = read_robot_config(root.child("robot"));
  auto p = dds::Participant::create(domain_of(common, robot), name);
  if (!p) throw std::runtime_error(p.error().describe());
  return p.value();
}

// Runs a program to its end with this process's stdout and stderr; its exit code (127: no such
// program, 1: it was killed).
int run_to_end(const std::vector<std::string>& argv) {
  std::fflush(stdout);
  std::fflush(stderr);
  const pid_t pid = fork();
  if (pid == 0) {
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    execv(args[0], args.data());
    _exit(127);
  }
  int status = 0;
  if (pid < 0 || waitpid(pid, &status, 0) != pid) return 1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 1;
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

void print_response(const nadine::RobotResponse& r, bool color) {
  const char* bold = color ? "\033[1m" : "";
  const char* dim = color ? "\033[2m" : "";
  const char* reset = color ? "\033[0m" : "";
  std::printf("%srobot:%s %s", bold, reset, r.text().c_str());
  if (r.is_last_segment()) {
    std::printf("  %s[%s %.2f | %s", dim, r.appraisal().emotion().c_str(), r.appraisal().intensity(),
                r.category().c_str());
    for (const auto& t : r.tool_calls())
      std::printf(" | tool %s%s", t.name().c_str(), t.error().empty() ? "" : (" (" + t.error() + ")").c_str());
    std::printf(" | %.0f ms]%s", r.timings().total_ms(), reset);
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

int command_up(const UpOptions& options, const fs::path& bin_dir) {
  // --keystore DIR: DDS Security and gRPC TLS for every child (they inherit NADINE_KEYSTORE).
  if (!options.keystore.empty()) setenv("NADINE_KEYSTORE", fs::absolute(options.keystore).c_str(), 1);
  const std::string path = resolve_config_path(options.common.config_path);
  // The whole file first, every section through its service's reader: a typo anywhere stops the
  // start here, before anything runs, instead of leaving a mesh without the service it breaks.
  const fs::path checker = bin_dir / "nadine-check-config";
  if (fs::exists(checker)) {
    if (run_to_end({checker.string(), "--config", path, "--quiet"}) != 0) {
      std::fprintf(stderr, "nadine up: %s has errors (above); nothing started\n", path.c_str());
      return 2;
    }
  } else {
    std::fprintf(stderr, "nadine up: %s is not built: the config is not checked before the start\n", checker.c_str());
  }
  ConfigNode root = load_robot_config(path);
  const RobotConfig robot = read_robot_config(root.child("robot"));
  const int domain = domain_of(options.common, robot);
  const LaunchPlan plan = read_launch_plan(root.child("services"));
  // The knowledge base loaded into memory-store once it is up: `services.knowledge` (a folder or
  // a file; relative to the config file; default `knowledge` beside it, i.e. configs/knowledge/),
  // `--knowledge PATH` overrides, `--no-knowledge` skips.
  const bool knowledge_flag = !options.knowledge.empty();
  fs::path knowledge_path = knowledge_flag ? options.knowledge : plan.knowledge;
  if (knowledge_path.is_relative() && !knowledge_flag) knowledge_path = fs::absolute(path).parent_path() / knowledge_path;
  std::string memory_listen = "127.0.0.1:50053";
  root.child("memory").get("listen", memory_listen);
  std::vector<std::string> only;
  {
    std::stringstream s(options.only);
    for (std::string item; std::getline(s, item, ',');) {
      if (item.empty()) continue;
      const bool known = std::any_of(plan.launch.begin(), plan.launch.end(), [&](const LaunchItem& l) { return l.name == item; });
      if (!known) throw ConfigError("--only: '" + item + "' is not in services.launch of " + path);
      only.push_back(item);
    }
  }
  std::vector<ChildSpec> children;
  for (const LaunchItem& item : plan.launch) {
    if (!only.empty() && std::find(only.begin(), only.end(), item.name) == only.end()) continue;
    const fs::path exe = bin_dir / item.name;
    if (!fs::exists(exe)) {
      std::fprintf(stderr, "nadine up: %s is not built yet, skipped\n", item.name.c_str());
      continue;
    }
    ChildSpec spec;
    spec.name = item.name;
    spec.restart = item.restart;
    // The domain always explicit: every child on the domain this supervisor holds the lock of.
    spec.argv = {exe.string(), "--config", fs::absolute(path).string(), "--domain", std::to_string(domain)};
    spec.argv.insert(spec.argv.end(), item.args.begin(), item.args.end());
    children.push_back(std::move(spec));
  }
  if (children.empty()) {
    std::fprintf(stderr, "nadine up: nothing to launch (services.launch in %s)\n", path.c_str());
    return 1;
  }
  if (options.check_config) {
    // Each service as it would be started, arguments included, with --check-config: it reads its
    // section (and the file) and exits 0 or 2 without binding, opening or writing anything.
    int failed = 0;
    for (const ChildSpec& child : children) {
      std::vector<std::string> argv = child.argv;
      argv.push_back("--check-config");
      const int code = run_to_end(argv);
      if (code != 0) {
        ++failed;
        std::fprintf(stderr, "nadine up --check-config: %s: exit %d\n", child.name.c_str(), code);
      }
    }
    if (failed > 0) {
      std::fprintf(stderr, "nadine up --check-config: %d of %zu services refuse %s\n", failed, children.size(), path.c_str());
      return 2;
    }
    std::printf("nadine up --check-config: %s is valid for all %zu services; nothing started\n", path.c_str(),
                children.size());
    return 0;
  }
  std::vector<MeshLock> locks;
  for (const ChildSpec& child : children) {
    MeshLock::Holder holder;
    std::optional<MeshLock> lock = MeshLock::acquire(domain, child.name, holder);
    if (!lock) {
      std::fprintf(stderr,
                   "nadine up: a mesh is already running on domain %d with %s (nadine up, pid %d); stop it first, "
                   "start this one with --domain N, or leave %s out with --only\n",
                   domain, child.name.c_str(), static_cast<int>(holder.pid), child.name.c_str());
      return 1;
    }
    locks.push_back(std::move(*lock));
  }
  install_stop_handlers();
  SupervisorOptions supervisor_options;
  supervisor_options.grace = std::chrono::milliseconds(plan.grace_ms);
  supervisor_options.color = use_color(STDOUT_FILENO);
  const bool memory_launched = std::any_of(children.begin(), children.end(), [](const ChildSpec& c) { return c.name == "memory-store"; });
  std::unique_ptr<KnowledgeLoader> loader;
  if (memory_launched && !options.no_knowledge && fs::exists(bin_dir / "nadine-memory")) {
    if (fs::exists(knowledge_path)) {
      loader = std::make_unique<KnowledgeLoader>(
          std::vector<std::string>{(bin_dir / "nadine-memory").string(), "--server", memory_listen, "ingest",
                                   fs::absolute(knowledge_path).string()},
          std::chrono::seconds(60));
    } else if (plan.knowledge_set || knowledge_flag) {
      std::fprintf(stderr, "nadine up: services.knowledge: %s does not exist, no knowledge loaded\n", knowledge_path.c_str());
    }
  }
  std::printf("nadine up: domain %d, config %s\n", domain, path.c_str());
  std::fflush(stdout);
  Supervisor supervisor(std::move(children), supervisor_options, std::cout);
  supervisor.start_all();
  int code = 0;
  while (!stop_requested()) {
    supervisor.poll(100ms);
    if (loader) loader->poll();
    // A service that refuses its config (exit 2) is not restarted; the robot is not run without it.
    if (const auto refused = supervisor.config_failure()) {
      std::fprintf(stderr, "nadine up: %s stopped on a config error (exit 2, its message above); stopping all services\n",
                   refused->c_str());
      code = 2;
      break;
    }
  }
  loader.reset();
  std::cout << "stopping all services\n";
  supervisor.stop_all();
  return code;
}

// -------------------------------------------------------------------------------------- status

int command_status(const StatusOptions& options) {
  const int wait_ms = options.wait_ms;
  auto participant = participant_for(options.common, "nadine-status");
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
  const bool verbose = options.verbose;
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

bool use_color(int fd) {
  const char* no_color = std::getenv("NO_COLOR");
  return isatty(fd) == 1 && (no_color == nullptr || *no_color == '\0');
}

int command_chat(const ChatOptions& options) {
  auto participant = participant_for(options.common, "nadine-chat");
  const bool color = use_color(STDOUT_FILENO);
  std::mutex print_mutex;
  std::set<std::string> unanswered;  // utterance ids sent whose last segment has not come
  std::condition_variable answered;
  auto link = AgentLink::create(participant, [&](const nadine::RobotResponse& r) {
                if (r.user_id().to_string() != options.user) return;
                std::lock_guard lock(print_mutex);
                print_response(r, color);
                if (r.is_last_segment()) {
                  unanswered.erase(r.utterance_id());
                  answered.notify_all();
                }
              }, /*with_presence=*/true).value();
  std::string last_mood;
  auto affect = dds::Subscriber<nadine::AffectState>::create(
                    participant, dds::topics::kAffectState,
                    [&](const nadine::AffectState& s) {
                      const std::string mood = s.mood().strength().to_string() + " " + s.mood().octant().to_string();
                      std::lock_guard lock(print_mutex);
                      if (mood == last_mood) return;
                      last_mood = mood;
                      std::printf("%s(mood: %s; emotion: %s %.2f)%s\n", color ? "\033[2m" : "", mood.c_str(),
                                  s.emotion().label().c_str(), s.emotion().intensity(), color ? "\033[0m" : "");
                      std::fflush(stdout);
                    })
                    .value();
  // The agent first, then the presence (with the name given): it greets a user it knows is there.
  bool agent_ready = link->wait_for_agent(5s);
  if (!agent_ready) {
    std::fprintf(stderr, "(no agent is running yet on domain %d; each line waits for it)\n", participant->domain_id());
  }
  if (agent_ready) link->send_presence(make_presence(options.user, options.name, true), 3s);
  std::fprintf(stderr, "You are %s%s%s. Type a line and press Enter; Ctrl-D ends.\n", options.user.c_str(),
               options.name.empty() ? "" : ", ", options.name.c_str());
  int unsent = 0;
  const bool interactive = isatty(STDIN_FILENO) == 1;
  for (std::string line; std::getline(std::cin, line);) {
    if (line.empty()) continue;
    if (!agent_ready) {
      agent_ready = link->wait_for_agent(60s);
      if (agent_ready) link->send_presence(make_presence(options.user, options.name, true), 3s);
    }
    if (!agent_ready) {
      std::fprintf(stderr, "nadine chat: no agent on domain %d; not sent: %s\n", participant->domain_id(), line.c_str());
      ++unsent;
      continue;
    }
    const nadine::Utterance u = make_utterance(options.user, line);
    {
      std::lock_guard lock(print_mutex);
      unanswered.insert(u.utterance_id());
    }
    link->send(u);
    if (!interactive) {
      // Lines from a pipe are a script: one turn at a time. Sent at once, each would interrupt the
      // agent's answer to the one before (a new utterance is a barge-in), and be lost.
      std::unique_lock lock(print_mutex);
      answered.wait_for(lock, 30s, [&] { return unanswered.count(u.utterance_id()) == 0; });
    }
  }
  link->wait_for_acknowledgments(2s);
  {
    // The replies still on their way arrive before the terminal returns.
    std::unique_lock lock(print_mutex);
    if (!answered.wait_for(lock, 15s, [&] { return unanswered.empty(); })) {
      std::fprintf(stderr, "nadine chat: %zu line(s) got no complete answer within 15 s\n", unanswered.size());
      ++unsent;
    }
  }
  link->send_presence(make_presence(options.user, options.name, false), 1s);
  return unsent > 0 ? 1 : 0;
}

// ----------------------------------------------------------------------------------------- say

int command_say(const SayOptions& options) {
  std::string text;
  for (const auto& word : options.words) text += (text.empty() ? "" : " ") + word;
  auto participant = participant_for(options.common, "nadine-say");
  const bool color = use_color(STDOUT_FILENO);
  std::mutex mutex;
  std::condition_variable arrived;
  std::deque<nadine::RobotResponse> responses;
  auto link = AgentLink::create(participant, [&](const nadine::RobotResponse& r) {
                std::lock_guard lock(mutex);
                responses.push_back(r);
                arrived.notify_all();
              }, /*with_presence=*/false).value();
  if (!link->wait_for_agent(10s)) {
    std::fprintf(stderr, "nadine say: no agent is running on domain %d (no active agent matched)\n",
                 participant->domain_id());
    return 1;
  }
  const nadine::Utterance u = make_utterance(options.user, text);
  link->send(u);
  const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(options.wait_ms);
  std::unique_lock lock(mutex);
  while (true) {
    if (!arrived.wait_until(lock, end, [&] { return !responses.empty(); })) break;
    const nadine::RobotResponse r = std::move(responses.front());
    responses.pop_front();
    if (r.utterance_id() != u.utterance_id()) continue;
    print_response(r, color);
    if (r.is_last_segment()) return 0;
  }
  std::fprintf(stderr, "nadine say: no complete answer within %d ms\n", options.wait_ms);
  return 1;
}

}  // namespace nadine::cli
