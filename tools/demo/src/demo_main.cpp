// nadine-demo (`nadine demo [--text]`): starts the whole mesh offline as supervised children,
// ingests the demo knowledge base, then plays configs/demo/scenario.yaml as "the world" (people
// arriving, speaking, leaving) and checks every reply against the step's expectations.
// Without --text the visitors reach the robot through its senses: the demo shows their faces to the
// camera (sensor/video_frame) and speaks their lines with flite into the microphone
// (sensor/audio_chunk), so vision enrols and recognises them and asr-bridge hears them; the demo
// learns each visitor's user id from vision's perception/user_state.
// Exit code 0 only when every step held. With --chaos each say-step is preceded by a SIGKILL of
// the next service in turn; the step runs only once the supervisor restarted it and its heartbeat
// is active again, and at the end every user turn must be in the memory store's data
// (`nadine-memory --data-dir <data>/memory export USER`).
#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <random>
#include <set>
#include <sstream>
#include <thread>

#include "nadine/cli/supervisor.h"
#include "nadine/common/clock.h"
#include "nadine/common/config.h"
#include "nadine/common/lifecycle.h"
#include "nadine/dds/endpoint.h"
#include "nadine/dds/environment.h"
#include "nadine/text/case.h"
#include "scenario.h"
#include "world_sensors.h"

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using nadine::demo::Scenario;
using nadine::demo::Step;
using nadine::demo::StepKind;
using SteadyClock = std::chrono::steady_clock;

namespace {

constexpr const char* kUsage = R"(usage: nadine-demo [--text] [--once | --keep-running] [--chaos] [--config FILE] [--scenario FILE]
                   [--knowledge DIR] [--domain N] [--bin-dir DIR] [--data-dir DIR] [--launch LIST]
                   [--record FILE.mcap]
  --text          the person types (perception/utterance and perception/user_state are written by
                  the demo); default: faces shown to the camera, lines spoken by flite into the
                  microphone, through vision and asr-bridge
  --once          exit after the scenario (the default when stdin is not a terminal)
  --keep-running  leave the mesh and the dashboard up after the scenario, and talk to the robot
                  from this terminal (or with `nadine chat`); Ctrl-C stops. The default on a terminal
  --chaos         before each spoken step SIGKILL the next service in turn and wait for its restart;
                  at the end every user turn must be in the memory store (nadine-memory export)
  --config        robot config (default configs/demo/robot.yaml); robot.data_dir is replaced by a
                  fresh directory unless --data-dir is given
  --data-dir      keep the robot's data here (reusing it makes the people known already)
  --launch        start only these services of services.launch (comma-separated; "none": no service):
                  the others run elsewhere, e.g. on other hosts, and the demo still waits for their
                  heartbeats; with memory-store elsewhere the memory checks ask it over gRPC
  --record        record every topic (video too) to an MCAP file with `nadine spy record` while the
                  demo runs (open it in Foxglove; see tools/spy/README.md)
Service output goes to <data-dir>/services.log.
)";

// Executables launched by the supervisor that publish no heartbeat (not run_service programs).
const std::set<std::string> kNoHeartbeat = {"actuator-sim"};

struct Options {
  bool text = false;
  bool keep_running = false;
  bool once = false;
  bool chaos = false;
  std::string config;
  std::string scenario;
  std::string knowledge;
  std::string bin_dir;
  std::string data_dir;
  int domain = -1;
  bool launch_all = true;
  std::set<std::string> launch;  // when !launch_all: the services this demo starts itself
  std::string record;  // --record FILE.mcap
};

fs::path source_dir() {
  // Run from a checkout (cwd) when configs/demo is there, else the tree this was built from.
  if (fs::exists("configs/demo/robot.yaml")) return fs::current_path();
  return NADINE_SOURCE_DIR;
}

fs::path self_dir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::current_path() : exe.parent_path();
}

std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// Runs argv to completion, returns (exit code, stdout+stderr).
std::pair<int, std::string> run_capture(const std::vector<std::string>& argv) {
  std::string cmd;
  for (const auto& a : argv) cmd += shell_quote(a) + " ";
  cmd += "2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return {-1, "popen failed"};
  std::string out;
  char buf[4096];
  while (size_t n = fread(buf, 1, sizeof(buf), pipe)) out.append(buf, n);
  const int status = pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

std::string new_id(const std::string& prefix) {
  static std::mt19937_64 rng(static_cast<std::uint64_t>(nadine::wall_clock_now()) ^ static_cast<std::uint64_t>(getpid()));
  std::ostringstream s;
  s << prefix << std::hex << (rng() & 0xffffffffffULL);
  return s.str();
}

double ms_since(SteadyClock::time_point t) {
  return std::chrono::duration<double, std::milli>(SteadyClock::now() - t).count();
}

// Heartbeats of the mesh, by service name.
class HeartbeatBoard {
 public:
  struct Beat {
    std::uint8_t state = 0;
    std::uint32_t pid = 0;
  };
  void on(const nadine::Heartbeat& hb) {
    std::lock_guard lock(mutex_);
    beats_[hb.service().to_string()] = {hb.state(), hb.pid()};
    changed_.notify_all();
  }
  // Waits until every name has an active heartbeat (from a process other than `not_pid` when set).
  bool wait_active(const std::vector<std::string>& names, std::chrono::milliseconds timeout, std::uint32_t not_pid = 0,
                   std::vector<std::string>* missing = nullptr) {
    std::unique_lock lock(mutex_);
    auto all = [&] {
      for (const auto& n : names) {
        auto it = beats_.find(n);
        if (it == beats_.end() || it->second.state != static_cast<std::uint8_t>(nadine::LifecycleState::kActive)) return false;
        if (not_pid != 0 && it->second.pid == not_pid) return false;
      }
      return true;
    };
    const bool ok = changed_.wait_for(lock, timeout, all);
    if (!ok && missing) {
      for (const auto& n : names) {
        auto it = beats_.find(n);
        if (it == beats_.end() || it->second.state != static_cast<std::uint8_t>(nadine::LifecycleState::kActive)) missing->push_back(n);
      }
    }
    return ok;
  }

 private:
  std::mutex mutex_;
  std::condition_variable changed_;
  std::map<std::string, Beat> beats_;
};

// The robot's reply to one step, assembled from its segments.
struct Reply {
  bool complete = false;
  std::string text;
  std::string emotion;
  float intensity = 0;
  std::string category;
  std::vector<std::string> tools;
  std::vector<std::string> tool_errors;
  double first_segment_ms = -1;  // from the step's start, measured here
  double done_ms = -1;
  float agent_total_ms = 0;
  float agent_first_token_ms = 0;
  std::string retrieved_json;
  std::string response_id;
  std::string last_spoken;  // the last segment with words: its speech ends the robot's turn
};

Reply collect_reply(nadine::dds::Subscriber<nadine::RobotResponse>& responses, const std::string& user,
                    const std::string& utterance_id, SteadyClock::time_point start, std::chrono::milliseconds timeout) {
  Reply reply;
  const auto end = start + timeout;
  std::string response_id;
  while (SteadyClock::now() < end) {
    auto r = responses.wait_next(50ms);
    if (!r) continue;
    if (r->user_id().to_string() != user) continue;
    if (!utterance_id.empty() && r->utterance_id() != utterance_id) continue;
    if (!response_id.empty() && r->response_id() != response_id) continue;
    response_id = r->response_id();
    reply.response_id = response_id;
    if (reply.first_segment_ms < 0) reply.first_segment_ms = ms_since(start);
    if (!reply.text.empty() && !r->text().empty()) reply.text += " ";
    reply.text += r->text();
    if (!r->text().empty()) reply.last_spoken = r->text();
    if (r->is_last_segment()) {
      reply.complete = true;
      reply.done_ms = ms_since(start);
      reply.emotion = r->appraisal().emotion().to_string();
      reply.intensity = r->appraisal().intensity();
      reply.category = r->category().to_string();
      for (const auto& t : r->tool_calls()) {
        reply.tools.push_back(t.name());
        reply.tool_errors.push_back(t.error());
      }
      reply.agent_total_ms = r->timings().total_ms();
      reply.agent_first_token_ms = r->timings().first_token_ms();
      reply.retrieved_json = r->retrieved_json();
      break;
    }
  }
  return reply;
}

// Waits for the robot to finish (or break off) speaking a reply: the animation engine speaks each
// segment in turn, so the turn ends with the speech of the last segment that has words.
bool wait_speech_done(nadine::dds::Subscriber<nadine::RobotSpeech>& speech, const Reply& reply,
                      std::chrono::milliseconds timeout) {
  return speech
      .wait_for([&](const nadine::RobotSpeech& e) {
        if (e.response_id() != reply.response_id) return false;
        return e.state() == "interrupted" || (e.state() == "finished" && e.text() == reply.last_spoken);
      }, timeout)
      .has_value();
}

// True when 127.0.0.1:port can be listened on now.
bool loopback_port_free(int port) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return false;
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  const int one = 1;
  setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one));  // as the services bind: TIME_WAIT is no conflict
  const bool free = bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) == 0;
  close(fd);
  return free;
}

// A port the OS has free on 127.0.0.1 (the services bind it a moment later), or -1.
int any_free_loopback_port() {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return -1;
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof(addr);
  int port = -1;
  if (bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) == 0 &&
      getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) == 0) {
    port = ntohs(addr.sin_port);
  }
  close(fd);
  return port;
}

bool on_path(const std::string& program) {
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "");
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    if (!dir.empty() && access((fs::path(dir) / program).c_str(), X_OK) == 0) return true;
  }
  return false;
}

// Why the visitors cannot come through the camera and microphone here ("" when they can).
std::string why_no_senses(const Scenario& scenario, const fs::path& bin_dir) {
  for (const char* service : {"vision", "asr-bridge"}) {
    if (!fs::exists(bin_dir / service)) return std::string(service) + " is not built";
  }
  if (!on_path("flite")) return "flite is not installed (Debian package flite)";
  for (const Step& step : scenario.steps) {
    if (step.kind != StepKind::kArrive) continue;
    const auto person = scenario.people.find(step.user);
    if (person == scenario.people.end() || person->second.face_image.empty()) return "the scenario gives " + step.user + " no face";
    if (!fs::exists(person->second.face_image)) return person->second.face_image + " is missing";
  }
  return "";
}

nadine::UserState presence(const std::string& user, bool present) {
  nadine::UserState s;
  s.user_id(user);
  s.present(present);
  s.is_new(false);
  s.emotion("neutral");
  s.emotion_confidence(0.0f);
  s.last_seen(nadine::wall_clock_now());
  s.is_active_user(present);
  s.stamp(nadine::SystemClock::instance().now());
  return s;
}

nadine::Utterance utterance(const std::string& user, const std::string& text) {
  nadine::Utterance u;
  u.utterance_id(new_id("demo-"));
  u.user_id(user);
  u.text(text);
  u.confidence(1.0f);
  const nadine::Nanos now = nadine::SystemClock::instance().now();
  u.start(now);
  u.end(now);
  u.is_final(true);
  u.stamp(now);
  return u;
}

int run(const Options& opt) {
  const fs::path src = source_dir();
  const fs::path config_path = opt.config.empty() ? src / "configs/demo/robot.yaml" : fs::path(opt.config);
  const fs::path scenario_path = opt.scenario.empty() ? src / "configs/demo/scenario.yaml" : fs::path(opt.scenario);
  const fs::path knowledge = opt.knowledge.empty() ? src / "configs/knowledge" : fs::path(opt.knowledge);
  const fs::path bin_dir = opt.bin_dir.empty() ? self_dir() : fs::path(opt.bin_dir);

  auto scenario = nadine::demo::load_scenario(scenario_path.string());
  if (!scenario) {
    std::fprintf(stderr, "nadine-demo: %s\n", scenario.error().message.c_str());
    return 2;
  }

  // The robot config, with a data directory of its own so that the first meeting is a first one.
  YAML::Node robot_yaml;
  try {
    robot_yaml = YAML::LoadFile(config_path.string());
    // NADINE__section__key overrides, as every service applies them (a host's addresses, say).
    nadine::apply_env_overrides(robot_yaml);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "nadine-demo: %s: %s\n", config_path.c_str(), e.what());
    return 2;
  }
  fs::path data_dir;
  if (!opt.data_dir.empty()) {
    data_dir = fs::absolute(opt.data_dir);
    fs::create_directories(data_dir);
  } else {
    std::string tmpl = (fs::temp_directory_path() / "nadine-demo-XXXXXX").string();
    if (!mkdtemp(tmpl.data())) {
      std::perror("nadine-demo: mkdtemp");
      return 1;
    }
    data_dir = tmpl;
  }
  robot_yaml["robot"]["data_dir"] = data_dir.string();
  int domain = opt.domain;
  if (domain < 0) domain = nadine::dds::resolve_domain_id(robot_yaml["robot"]["domain"] ? robot_yaml["robot"]["domain"].as<int>() : 0);
  robot_yaml["robot"]["domain"] = domain;
  // A robot already running on this host holds the default ports: this mesh takes free ones.
  struct Listener {
    const char* section;
    const char* agent_key;  // where the agent is told the address ("" for none)
    int default_port;
  };
  for (const Listener& l : {Listener{"llm", "llm_address", 50051}, Listener{"tools", "tools_address", 50052},
                            Listener{"memory", "memory_address", 50053}, Listener{"dashboard", "", 8080}}) {
    const std::string configured = robot_yaml[l.section]["listen"] ? robot_yaml[l.section]["listen"].as<std::string>()
                                                                   : "127.0.0.1:" + std::to_string(l.default_port);
    const int port = std::atoi(configured.substr(configured.rfind(':') + 1).c_str());
    if (port == 0 || loopback_port_free(port)) continue;
    const int free_port = any_free_loopback_port();
    if (free_port <= 0) continue;
    const std::string address = "127.0.0.1:" + std::to_string(free_port);
    std::printf("(%s is taken on this host, by another robot perhaps: %s listens on %s)\n", configured.c_str(), l.section,
                address.c_str());
    robot_yaml[l.section]["listen"] = address;
    if (*l.agent_key) robot_yaml["agent"][l.agent_key] = address;
  }
  const fs::path runtime_config = data_dir / "robot.yaml";
  {
    std::ofstream out(runtime_config);
    out << "# written by nadine-demo from " << config_path.string() << "\n" << robot_yaml << "\n";
  }
  const std::string memory_addr = robot_yaml["memory"] && robot_yaml["memory"]["listen"]
                                      ? robot_yaml["memory"]["listen"].as<std::string>()
                                      : std::string("127.0.0.1:50053");

  // The memory store's own data (SQLite, read directly: turns and segments, whatever the server
  // has or has not segmented yet).
  fs::path memory_dir = data_dir / "memory";
  if (robot_yaml["memory"] && robot_yaml["memory"]["data_dir"]) {
    const fs::path configured = robot_yaml["memory"]["data_dir"].as<std::string>();
    memory_dir = configured.is_absolute() ? configured : data_dir / configured;
  }
  // With memory-store on another host its data dir is not ours to read: ask the service (its
  // segments, which hold the text of every closed session's turns).
  const bool memory_here = opt.launch_all || opt.launch.count("memory-store") > 0;
  auto memory_of = [&](const std::string& user) {
    if (!memory_here) return run_capture({(bin_dir / "nadine-memory").string(), "--server", memory_addr, "export", user});
    return run_capture({(bin_dir / "nadine-memory").string(), "--data-dir", memory_dir.string(), "export", user});
  };

  // Through the senses unless typed, or unless this machine cannot (then say why and type).
  bool senses = !opt.text;
  if (senses) {
    const std::string why = why_no_senses(*scenario, bin_dir);
    if (!why.empty()) {
      std::printf("(the visitors cannot reach the camera and microphone: %s; they type instead, as with --text)\n", why.c_str());
      senses = false;
    }
  }

  // Children.
  std::vector<nadine::cli::ChildSpec> children;
  std::vector<std::string> heartbeat_names;
  std::set<std::string> launch_list;
  for (const auto& item : robot_yaml["services"]["launch"]) {
    nadine::cli::ChildSpec spec;
    std::vector<std::string> extra;
    if (item.IsScalar()) {
      spec.name = item.as<std::string>();
    } else {
      spec.name = item["name"].as<std::string>();
      if (item["args"]) extra = item["args"].as<std::vector<std::string>>();
      if (item["restart"]) spec.restart = item["restart"].as<bool>();
    }
    if (!senses && (spec.name == "asr-bridge" || spec.name == "sensor-gateway" || spec.name == "vision")) continue;
    launch_list.insert(spec.name);
    if (!opt.launch_all && !opt.launch.count(spec.name)) {
      // Started elsewhere (another host's `nadine up`): only its heartbeat is awaited here.
      if (!kNoHeartbeat.count(spec.name)) heartbeat_names.push_back(spec.name);
      continue;
    }
    const fs::path exe = bin_dir / spec.name;
    if (!fs::exists(exe)) {
      std::printf("(%s is not built in %s; skipped)\n", spec.name.c_str(), bin_dir.c_str());
      continue;
    }
    // actuator-sim is a plain program (no robot config): it takes the domain only.
    if (kNoHeartbeat.count(spec.name)) spec.argv = {exe.string(), "--domain", std::to_string(domain)};
    else spec.argv = {exe.string(), "--config", runtime_config.string(), "--domain", std::to_string(domain)};
    spec.argv.insert(spec.argv.end(), extra.begin(), extra.end());
    if (!kNoHeartbeat.count(spec.name)) heartbeat_names.push_back(spec.name);
    children.push_back(std::move(spec));
  }
  for (const auto& name : opt.launch) {
    if (!launch_list.count(name)) {
      std::fprintf(stderr, "nadine-demo: --launch: %s is not in services.launch of %s%s\n", name.c_str(), config_path.c_str(),
                   senses ? "" : " (or not used when the visitors type)");
      return 2;
    }
  }
  for (const char* needed : {"agent", "llm-gateway", "memory-store"}) {
    if (std::find(heartbeat_names.begin(), heartbeat_names.end(), needed) == heartbeat_names.end()) {
      std::fprintf(stderr, "nadine-demo: %s is not built (or not in services.launch); the demo needs it\n", needed);
      return 1;
    }
  }
  std::vector<std::string> chaos_victims;
  for (const auto& c : children) chaos_victims.push_back(c.name);
  if (!opt.record.empty()) {
    // The recorder runs beside the mesh (not a chaos victim) and closes its file when stopped.
    const fs::path spy = bin_dir / "nadine-spy";
    if (!fs::exists(spy)) {
      std::fprintf(stderr, "nadine-demo: --record needs nadine-spy, not built in %s\n", bin_dir.c_str());
      return 1;
    }
    children.push_back({"recorder", {spy.string(), "record", fs::absolute(opt.record).string(), "--format", "mcap", "--video",
                                     "--domain", std::to_string(domain)}, false});
  }

  std::printf("\033[1m%s\033[0m\n", scenario->title.c_str());
  std::printf("domain %d, data %s, bin %s\n", domain, data_dir.c_str(), bin_dir.c_str());
  std::printf("%s\n", senses ? "visitors come through the senses: faces to the camera (vision), voices by flite to the microphone (asr-bridge)"
                              : "visitors are typed: the demo writes perception/user_state and perception/utterance");
  std::fflush(stdout);

  auto participant = nadine::dds::Participant::create(domain, "nadine-demo");
  if (!participant) {
    std::fprintf(stderr, "nadine-demo: %s\n", participant.error().describe().c_str());
    return 1;
  }
  HeartbeatBoard board;
  auto heartbeats = nadine::dds::Subscriber<nadine::Heartbeat>::create(*participant, nadine::dds::topics::kHeartbeat,
                                                                        [&](const nadine::Heartbeat& hb) { board.on(hb); })
                        .value();
  std::mutex affect_mutex;
  std::string mood = "?", emotion = "?";
  auto affect = nadine::dds::Subscriber<nadine::AffectState>::create(
                    *participant, nadine::dds::topics::kAffectState,
                    [&](const nadine::AffectState& s) {
                      std::lock_guard lock(affect_mutex);
                      mood = s.mood().strength().to_string() + " " + s.mood().octant().to_string();
                      char e[64];
                      std::snprintf(e, sizeof(e), "%s %.2f", s.emotion().label().c_str(), s.emotion().intensity());
                      emotion = e;
                    })
                    .value();
  auto responses = nadine::dds::Subscriber<nadine::RobotResponse>::create(*participant, nadine::dds::topics::kRobotResponse).value();
  auto turns = nadine::dds::Subscriber<nadine::DialogueTurn>::create(*participant, nadine::dds::topics::kDialogueTurn).value();
  auto utterances = nadine::dds::Publisher<nadine::Utterance>::create(*participant, nadine::dds::topics::kUtterance).value();
  auto speech = nadine::dds::Subscriber<nadine::RobotSpeech>::create(*participant, nadine::dds::topics::kRobotSpeech).value();
  // Its own queue: the first sound of each answer (robot_speech started, stamped with the play time
  // of its first sample) against the end of the visitor's speech, without taking events from `speech`.
  auto first_sound = nadine::dds::Subscriber<nadine::RobotSpeech>::create(*participant, nadine::dds::topics::kRobotSpeech).value();
  // Typed visitors are written here; seen ones are read from vision.
  std::unique_ptr<nadine::dds::Publisher<nadine::UserState>> people;
  std::unique_ptr<nadine::dds::Subscriber<nadine::UserState>> seen;
  std::unique_ptr<nadine::dds::Subscriber<nadine::Utterance>> heard;
  if (senses) {
    seen = nadine::dds::Subscriber<nadine::UserState>::create(*participant, nadine::dds::topics::kUserState).value();
    heard = nadine::dds::Subscriber<nadine::Utterance>::create(*participant, nadine::dds::topics::kUtterance).value();
  } else {
    people = nadine::dds::Publisher<nadine::UserState>::create(*participant, nadine::dds::topics::kUserState).value();
  }

  // The supervisor lives on its own thread; chaos reaches it under the mutex.
  std::ofstream service_log(data_dir / "services.log");
  nadine::cli::SupervisorOptions sup_options;
  sup_options.color = false;
  sup_options.initial_backoff = 200ms;
  sup_options.grace = 3000ms;
  std::mutex supervisor_mutex;
  nadine::cli::Supervisor supervisor(children, sup_options, service_log);
  std::atomic<bool> stop_polling{false};
  supervisor.start_all();
  std::thread poller([&] {
    while (!stop_polling) {
      std::lock_guard lock(supervisor_mutex);
      supervisor.poll(50ms);
    }
  });
  std::once_flag shut_down;
  auto shutdown = [&] {
    std::call_once(shut_down, [&] {
      stop_polling = true;
      poller.join();
      supervisor.stop_all();
      service_log.flush();
    });
  };
  // Ctrl-C or SIGTERM at any point stops every child before the demo ends: a demo killed
  // mid-scenario must not leave a robot running behind it.
  nadine::install_stop_handlers();
  std::atomic<bool> finished{false};
  std::thread stop_watcher([&] {
    while (!finished && !nadine::stop_requested()) std::this_thread::sleep_for(100ms);
    if (finished) return;
    std::printf("\nnadine-demo: stopping the services\n");
    std::fflush(stdout);
    shutdown();
    std::_Exit(130);
  });
  struct WatcherJoin {
    std::atomic<bool>& finished;
    std::thread& thread;
    ~WatcherJoin() {
      finished = true;
      if (thread.joinable()) thread.join();
    }
  } watcher_join{finished, stop_watcher};

  const auto boot = SteadyClock::now();
  std::vector<std::string> missing;
  if (!board.wait_active(heartbeat_names, 90s, 0, &missing)) {
    std::string m;
    for (const auto& n : missing) m += " " + n;
    std::fprintf(stderr, "nadine-demo: no active heartbeat within 90 s from:%s (see %s)\n", m.c_str(), (data_dir / "services.log").c_str());
    shutdown();
    return 1;
  }
  std::printf("mesh up: %zu services active in %.0f ms\n", heartbeat_names.size(), ms_since(boot));
  std::string dashboard_url;
  // Its page listens on the host it runs on (loopback): shown only when that is this one.
  if ((opt.launch_all || opt.launch.count("dashboard")) &&
      std::find(heartbeat_names.begin(), heartbeat_names.end(), "dashboard") != heartbeat_names.end()) {
    dashboard_url = "http://" + (robot_yaml["dashboard"] && robot_yaml["dashboard"]["listen"]
                                     ? robot_yaml["dashboard"]["listen"].as<std::string>()
                                     : std::string("127.0.0.1:8080")) + "/";
    std::printf("dashboard: %s (the robot's face, the conversation, its mood)\n", dashboard_url.c_str());
  }

  // The knowledge base.
  if (fs::exists(knowledge)) {
    auto [code, out] = run_capture({(bin_dir / "nadine-memory").string(), "--server", memory_addr, "ingest", knowledge.string()});
    while (!out.empty() && out.back() == '\n') out.pop_back();
    std::printf("knowledge: %s\n", out.c_str());
    if (code != 0) {
      std::fprintf(stderr, "nadine-demo: ingesting %s failed (exit %d)\n", knowledge.c_str(), code);
      shutdown();
      return 1;
    }
  }
  std::unique_ptr<nadine::demo::WorldCamera> camera;
  std::unique_ptr<nadine::demo::WorldMicrophone> microphone;
  if (senses) {
    auto cam = nadine::demo::WorldCamera::create(*participant);
    auto mic = nadine::demo::WorldMicrophone::create(*participant);
    if (!cam || !mic) {
      std::fprintf(stderr, "nadine-demo: cannot publish the world's camera and microphone\n");
      shutdown();
      return 1;
    }
    camera = std::move(cam).value();
    microphone = std::move(mic).value();
  }
  if (!utterances->wait_for_matched(1, 30s) || !responses->wait_for_matched(1, 30s) || (people && !people->wait_for_matched(1, 30s))) {
    std::fprintf(stderr, "nadine-demo: the agent did not match our topics within 30 s\n");
    shutdown();
    return 1;
  }
  std::printf("\n");

  const auto timeout = std::chrono::milliseconds(static_cast<long>(scenario->timeout_s * 1000));
  int failed = 0, index = 0;
  std::size_t next_victim = 0;
  std::map<std::string, std::vector<std::string>> said;  // user id → what they said, for the memory check
  std::optional<Reply> talked_over;  // the answer a barge-in step speaks over
  std::map<std::string, std::string> vision_id;          // scenario label → the user id vision gave
  auto id_of = [&](const std::string& label) {
    const auto it = vision_id.find(label);
    return it == vision_id.end() ? label : it->second;
  };
  for (const Step& step : scenario->steps) {
    ++index;
    if (!step.note.empty()) std::printf("\033[2m— %s\033[0m\n", step.note.c_str());
    if (opt.chaos && (step.kind == StepKind::kSay || step.kind == StepKind::kArrive) && !chaos_victims.empty()) {
      const std::string victim = chaos_victims[next_victim++ % chaos_victims.size()];
      pid_t pid = 0;
      {
        std::lock_guard lock(supervisor_mutex);
        pid = supervisor.pid_of(victim);
        if (pid > 0) ::kill(pid, SIGKILL);
      }
      const auto t0 = SteadyClock::now();
      bool back = true;
      if (kNoHeartbeat.count(victim)) {
        back = false;
        while (ms_since(t0) < 30000) {
          {
            std::lock_guard lock(supervisor_mutex);
            const pid_t now = supervisor.pid_of(victim);
            if (now > 0 && now != pid) { back = true; break; }
          }
          std::this_thread::sleep_for(20ms);  // polling the supervisor's table, not synchronising on time
        }
      } else {
        // The reader that has listened since the start must hear the new writer: it once missed it
        // in about one run in four (Fast DDS's default of 10 instances on a keyed topic, with 11
        // services beating; common/dds/src/qos.cpp).
        back = board.wait_active({victim}, 30s, static_cast<std::uint32_t>(pid));
      }
      std::printf("\033[33m[chaos] SIGKILL %s (pid %d): %s in %.0f ms\033[0m\n", victim.c_str(), pid,
                  back ? "back" : "NOT back", ms_since(t0));
      if (!back) ++failed;
      // Whoever consumes our topics must have re-matched before we speak.
      utterances->wait_for_matched(1, 30s);
      if (people) people->wait_for_matched(1, 30s);
    }
    while (responses->wait_next(0ms)) {
    }  // stale segments from an earlier step
    const auto start = SteadyClock::now();
    Reply reply;
    nadine::Nanos speech_end = 0;  // the end of the visitor's speech (kSay), on the monotonic clock
    bool expects_reply = !step.expect.empty();
    const std::string user = id_of(step.user);
    switch (step.kind) {
      case StepKind::kArrive: {
        std::printf("\033[36m%s arrives\033[0m (%s)\n", step.person.c_str(), step.user.c_str());
        std::string id = step.user;
        if (senses) {
          // Shown to the camera; who vision says she is decides the user id from here on.
          const auto& person = scenario->people.at(step.user);
          while (seen->wait_next(0ms)) {
          }
          if (auto shown = camera->show({person.face_image, person.face_crop, person.face_scale}); !shown) {
            std::printf("   \033[31m✗ step %d: %s\033[0m\n", index, shown.error().message.c_str());
            ++failed;
            continue;
          }
          auto state = seen->wait_for([](const nadine::UserState& u) { return u.present() && !u.user_id().to_string().empty(); }, timeout);
          if (!state) {
            std::printf("   \033[31m✗ step %d: vision did not see %s within %.0f s\033[0m\n", index, step.person.c_str(), scenario->timeout_s);
            ++failed;
            continue;
          }
          id = state->user_id().to_string();
          std::string problem;
          if (vision_id.count(step.user) && vision_id[step.user] != id) {
            problem = "vision took " + step.person + " (" + vision_id[step.user] + ") for " + id;
          }
          for (const auto& [label, other] : vision_id) {
            if (label != step.user && other == id) problem = "vision took " + step.person + " for " + label + " (" + id + ")";
          }
          std::printf("   \033[2m[vision: %s %s, %s, bearing %.0f°, %.1f m, after %.0f ms]\033[0m\n", id.c_str(),
                      state->is_new() ? "enrolled" : "recognised", state->emotion().c_str(), state->location().bearing_deg(),
                      state->location().distance_m(), ms_since(start));
          if (!problem.empty()) {
            std::printf("   \033[31m✗ step %d: %s\033[0m\n", index, problem.c_str());
            ++failed;
          }
          vision_id[step.user] = id;
        } else {
          people->write(presence(step.user, true));
        }
        if (expects_reply) reply = collect_reply(*responses, id, "", start, timeout);
        break;
      }
      case StepKind::kSay: {
        std::printf("\033[1m%s:\033[0m %s\n", step.person.c_str(), step.text.c_str());
        said[user].push_back(step.text);
        expects_reply = true;
        if (senses) {
          const auto& person = scenario->people.at(step.user);
          while (heard->wait_next(0ms)) {
          }
          auto spoken = microphone->say(step.text, person.voice, data_dir.string());
          if (!spoken) {
            std::printf("   \033[31m✗ step %d: %s\033[0m\n", index, spoken.error().message.c_str());
            ++failed;
            continue;
          }
          auto u = heard->wait_for([](const nadine::Utterance& x) { return x.is_final(); },
                                   timeout + std::chrono::milliseconds(static_cast<long>(*spoken * 1000)));
          if (!u) {
            std::printf("   \033[31m✗ step %d: asr-bridge heard nothing\033[0m\n", index);
            ++failed;
            continue;
          }
          const auto heard_at = SteadyClock::now();
          std::printf("   \033[2m[heard: \"%s\" (confidence %.2f, %s), %.0f ms after the end of speech]\033[0m\n", u->text().c_str(),
                      u->confidence(), u->user_id().to_string().empty() ? "nobody" : u->user_id().c_str(),
                      static_cast<double>(nadine::SystemClock::instance().now() - u->end()) / 1e6);
          said[user].back() = u->text();  // memory keeps what was heard
          if (step.over_robot_after_s >= 0 && talked_over) {
            // Said over the robot's answer: asr-bridge heard it through the echo canceller, and
            // the robot broke off (speech/robot_speech interrupted).
            const auto cut = speech->wait_for([&](const nadine::RobotSpeech& e) {
              if (e.response_id() != talked_over->response_id) return false;
              return e.state() == "interrupted" || (e.state() == "finished" && e.text() == talked_over->last_spoken);
            }, 10s);
            const bool interrupted = cut && cut->state() == "interrupted";
            if (interrupted) {
              std::printf("   \033[2m[the robot stopped %.0f ms after %s began talking over it]\033[0m\n",
                          static_cast<double>(cut->stamp() - microphone->last_line_started()) / 1e6, step.person.c_str());
            } else {
              std::printf("   \033[31m✗ step %d: the robot did not stop when %s talked over it\033[0m\n", index, step.person.c_str());
              ++failed;
            }
            talked_over.reset();
          }
          speech_end = u->end();
          reply = collect_reply(*responses, u->user_id().to_string(), u->utterance_id(), heard_at, timeout);
        } else {
          const nadine::Utterance u = utterance(user, step.text);
          speech_end = u.end();
          utterances->write(u);
          reply = collect_reply(*responses, user, u.utterance_id(), start, timeout);
        }
        break;
      }
      case StepKind::kLeave: {
        std::printf("\033[36m%s leaves\033[0m\n", step.person.c_str());
        if (senses) {
          // Gone once vision says so (after its leave hysteresis); only then can she come back.
          camera->show_nobody();
          const bool gone = seen->wait_for([&](const nadine::UserState& u) { return u.user_id().to_string() == user && !u.present(); },
                                           timeout)
                                .has_value();
          std::printf("   \033[2m[vision: %s %s after %.0f ms]\033[0m\n", user.c_str(), gone ? "gone" : "STILL SEEN", ms_since(start));
          if (!gone) {
            std::printf("   \033[31m✗ step %d: vision still sees %s\033[0m\n", index, step.person.c_str());
            ++failed;
          }
        } else {
          people->write(presence(user, false));
        }
        // The agent closes the session with an event turn; wait for it so the next arrival is new.
        bool closed = false;
        const auto end = start + timeout;
        while (!closed && SteadyClock::now() < end) {
          auto t = turns->wait_next(50ms);
          closed = t && t->user_id().to_string() == user && t->session_end();
        }
        std::printf("   \033[2m(session %s after %.0f ms)\033[0m\n", closed ? "closed" : "NOT closed", ms_since(start));
        if (!closed) {
          std::printf("   \033[31m✗ step %d: the agent did not close the session\033[0m\n", index);
          ++failed;
        }
        continue;
      }
      case StepKind::kCheckMemory: {
        auto [code, out] = memory_of(user);
        const bool found = code == 0 && nadine::text::ascii_lower(out).find(nadine::text::ascii_lower(step.text)) != std::string::npos;
        const bool held = code == 0 && found != step.absent;
        std::printf("   memory of %s %s \"%s\": %s\n", step.person.c_str(), step.absent ? "lacks" : "holds", step.text.c_str(),
                    held ? "\033[32myes\033[0m" : "\033[31mNO\033[0m");
        if (!held) ++failed;
        continue;
      }
    }
    if (!expects_reply) continue;
    if (reply.complete || !reply.text.empty()) {
      std::string mood_now, emotion_now;
      {
        std::lock_guard lock(affect_mutex);
        mood_now = mood;
        emotion_now = emotion;
      }
      std::printf("\033[1mrobot:\033[0m %s\n", reply.text.c_str());
      std::printf("   \033[2m[appraisal %s %.2f | %s | emotion %s | mood %s", reply.emotion.c_str(), reply.intensity,
                  reply.category.c_str(), emotion_now.c_str(), mood_now.c_str());
      for (std::size_t i = 0; i < reply.tools.size(); ++i) {
        std::printf(" | tool %s%s", reply.tools[i].c_str(), reply.tool_errors[i].empty() ? "" : (" (" + reply.tool_errors[i] + ")").c_str());
      }
      std::printf(" | first segment %.0f ms, done %.0f ms, agent %.0f ms", reply.first_segment_ms, reply.done_ms,
                  reply.agent_total_ms);
      if (speech_end > 0 && !reply.last_spoken.empty()) {
        const auto began = first_sound->wait_for([&](const nadine::RobotSpeech& e) {
          return e.response_id() == reply.response_id && e.state() == "started";
        }, 10s);
        if (began) std::printf(" | end of speech -> first audio %.0f ms", static_cast<double>(began->stamp() - speech_end) / 1e6);
      }
      std::printf("]\033[0m\n");
    } else {
      std::printf("\033[1mrobot:\033[0m (nothing within %.0f s)\n", scenario->timeout_s);
    }
    for (const auto& passage : step.expect.retrieved) {
      // Show where the expected passage came from: the knowledge the agent put into the prompt.
      const auto at = nadine::text::ascii_lower(reply.retrieved_json).find(nadine::text::ascii_lower(passage));
      if (at != std::string::npos) {
        const std::size_t from = at > 60 ? at - 60 : 0;
        std::printf("   \033[2m[retrieved: …%s…]\033[0m\n", reply.retrieved_json.substr(from, passage.size() + 120).c_str());
      }
    }
    const std::string problem = nadine::demo::check_expectation(step.expect, reply.text, reply.tools, reply.complete, reply.retrieved_json);
    if (problem.empty()) {
      if (!step.expect.empty()) std::printf("   \033[32m✓ step %d held\033[0m\n", index);
    } else {
      std::printf("   \033[31m✗ step %d: %s\033[0m\n", index, problem.c_str());
      ++failed;
    }
    std::fflush(stdout);
    // A visitor waits for the robot to finish speaking, as people do, unless the next line is said
    // over the answer (a barge-in step): then it comes that long after the robot began.
    const std::size_t next_step = static_cast<std::size_t>(index);  // index is 1-based: the next one
    const bool next_talks_over = senses && next_step < scenario->steps.size() &&
                                 scenario->steps[next_step].kind == StepKind::kSay &&
                                 scenario->steps[next_step].over_robot_after_s >= 0;
    if (next_talks_over && !reply.response_id.empty()) {
      talked_over = reply;
      const auto began = speech->wait_for([&](const nadine::RobotSpeech& e) {
        return e.response_id() == reply.response_id && e.state() == "started";
      }, 30s);
      if (!began) std::printf("   \033[33m(the robot did not begin speaking within 30 s)\033[0m\n");
      std::this_thread::sleep_for(std::chrono::milliseconds(
          static_cast<long>(scenario->steps[next_step].over_robot_after_s * 1000)));
    } else if (senses && !reply.last_spoken.empty()) {
      if (!wait_speech_done(*speech, reply, 60s)) std::printf("   \033[33m(the robot did not finish speaking within 60 s)\033[0m\n");
      // The visitor's turn-taking pause. It must outlast asr-bridge's self_voice.tail_ms (300 ms),
      // during which the microphone is still taken for the robot's own voice.
      std::this_thread::sleep_for(600ms);
    }
  }

  if (opt.chaos) {
    // Every user turn of the conversation must have reached the memory store despite the kills.
    for (const auto& [user, texts] : said) {
      auto [code, out] = memory_of(user);
      for (const auto& text : texts) {
        if (code != 0 || nadine::text::ascii_lower(out).find(nadine::text::ascii_lower(text)) == std::string::npos) {
          std::printf("\033[31m✗ memory of %s lacks the turn \"%s\"\033[0m\n", user.c_str(), text.c_str());
          ++failed;
        }
      }
    }
  }

  std::printf("\n%s: %d of %zu steps held\n", failed == 0 ? "\033[32mPASS\033[0m" : "\033[31mFAIL\033[0m",
              static_cast<int>(scenario->steps.size()) - std::min<int>(failed, static_cast<int>(scenario->steps.size())),
              scenario->steps.size());
  std::fflush(stdout);
  const bool keep_running = opt.keep_running || (!opt.once && isatty(STDIN_FILENO));
  if (keep_running) {
    // The last visitor comes back to chat: what is typed here is what they say.
    const std::string label = scenario->steps.empty() ? "u-guest" : scenario->steps.back().user;
    const std::string user = id_of(label);
    if (senses && scenario->people.count(label)) {
      const auto& p = scenario->people.at(label);
      if (auto shown = camera->show({p.face_image, p.face_crop, p.face_scale}); !shown) {
        std::printf("\033[33m(the camera cannot show %s: %s)\033[0m\n", label.c_str(), shown.error().message.c_str());
      }
    }
    std::printf("\nThe robot stays up%s. Type to talk to it as %s (an empty line or Ctrl-D ends, Ctrl-C stops);\n"
                "from another terminal: nadine chat --config %s --domain %d --user %s\n",
                dashboard_url.empty() ? "" : (", the dashboard at " + dashboard_url).c_str(), user.c_str(), runtime_config.c_str(),
                domain, user.c_str());
    std::fflush(stdout);
    std::string line;
    while (!nadine::stop_requested()) {
      std::printf("\033[1myou:\033[0m ");
      std::fflush(stdout);
      if (!std::getline(std::cin, line) || line.empty()) break;
      const nadine::Utterance u = utterance(user, line);
      utterances->write(u);
      const Reply r = collect_reply(*responses, user, u.utterance_id(), SteadyClock::now(), timeout);
      std::printf("\033[1mrobot:\033[0m %s\n", r.text.empty() ? "(no answer)" : r.text.c_str());
    }
    if (!isatty(STDIN_FILENO)) {
      while (!nadine::stop_requested()) std::this_thread::sleep_for(200ms);  // --keep-running from a script: until signalled
    }
  }
  shutdown();
  return failed == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  Options opt;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "nadine-demo: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--text") opt.text = true;
    else if (a == "--keep-running") opt.keep_running = true;
    else if (a == "--once") opt.once = true;
    else if (a == "--chaos") opt.chaos = true;
    else if (a == "--config") opt.config = value();
    else if (a == "--scenario") opt.scenario = value();
    else if (a == "--knowledge") opt.knowledge = value();
    else if (a == "--bin-dir") opt.bin_dir = value();
    else if (a == "--data-dir") opt.data_dir = value();
    else if (a == "--domain") {
      // The whole value, an integer in [0, 232]: "abc" or "300" is a mistake, not domain 0.
      const std::string text = value();
      const bool digits = !text.empty() && text.size() <= 3 && text.find_first_not_of("0123456789") == std::string::npos;
      if (!digits || std::stoi(text) > 232) {
        std::fprintf(stderr, "nadine-demo: --domain: '%s' is not a domain id in [0, 232]\n", text.c_str());
        return 2;
      }
      opt.domain = std::stoi(text);
    }
    else if (a == "--launch") {
      opt.launch_all = false;
      std::stringstream names(value());
      for (std::string name; std::getline(names, name, ',');) {
        if (!name.empty() && name != "none") opt.launch.insert(name);
      }
    }
    else if (a == "--record") opt.record = value();
    else if (a == "-h" || a == "--help") return std::printf("%s", kUsage), 0;
    else {
      std::fprintf(stderr, "nadine-demo: unknown argument %s\n%s", a.c_str(), kUsage);
      return 2;
    }
  }
  signal(SIGPIPE, SIG_IGN);
  try {
    return run(opt);
  } catch (const nadine::ConfigError& e) {  // NADINE_DOMAIN=abc, a bad config
    std::fprintf(stderr, "nadine-demo: %s\n", e.what());
    return 2;
  }
}
