// nadine-bench-e2e (`nadine bench e2e`): the robot's reaction time, from the end of a typed
// utterance (perception/utterance written) to the first speech/audio_out chunk of its reply,
// with a scripted OpenAI-compatible LLM (nadine-scripted-llm) at each first-token delay.
// The mesh is brought up by `nadine-demo --keep-running` (llm-gateway pointed at the scripted
// server through NADINE_LLM_URL). Stages: utterance → first robot_response segment (agent:
// retrieval, LLM to the first sentence) → first audio chunk (animation-engine: TTS, prebuffer);
// plus the agent's own timings field of the last segment.
#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "bench_child.h"
#include "nadine/common/clock.h"
#include "nadine/dds/endpoint.h"
#include "nadine/dds/environment.h"

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using SteadyClock = std::chrono::steady_clock;

namespace {

constexpr const char* kUsage = R"(usage: nadine-bench-e2e [--iterations N] [--warmup N] [--delays 0,300] [--domain N]
                        [--bin-dir DIR] [--json]
Brings up the mesh once per first-token delay (ms) of the scripted LLM and times N typed turns.
)";

using nadine::demo::bench::Child;
using nadine::demo::bench::percentile;
using nadine::demo::bench::spawn;

double ms(SteadyClock::time_point a, SteadyClock::time_point b) { return std::chrono::duration<double, std::milli>(b - a).count(); }


struct Samples {
  std::map<std::string, std::vector<double>> stage;  // name → ms
  int failures = 0;
};

const std::vector<std::string> kStages = {"utterance->first_segment", "first_segment->first_audio", "utterance->first_audio",
                                          "agent.retrieve_ms", "agent.contextualise_ms", "agent.first_token_ms", "agent.total_ms"};

std::string self_dir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? "." : exe.parent_path().string();
}

Samples run_delay(int delay_ms, int iterations, int warmup, int domain, const std::string& bin) {
  Samples s;
  // The scripted LLM answers every chat with the agent's structured answer, streamed word by word.
  const std::string answer =
      R"({"response": "That sounds lovely. Tomatoes need a lot of sun, so a bright spot is best.", "emotion": {"label": "happiness", "intensity": 0.5, "cause": "the garden"}, "interaction_category": "small_talk", "gesture": "nod"})";
  Child llm = spawn({bin + "/nadine-scripted-llm", "--port", "0", "--first-token-ms", std::to_string(delay_ms), "--reply", answer}, {});
  std::string line;
  if (!llm.read_until("listening on", &line, 10s)) {
    std::fprintf(stderr, "nadine-bench-e2e: nadine-scripted-llm did not start\n");
    llm.stop();
    s.failures = iterations;
    return s;
  }
  const std::string url = line.substr(line.find("http://"), line.find_last_not_of("\r\n") - line.find("http://") + 1);
  const fs::path src = fs::exists("configs/demo/robot.yaml") ? fs::current_path() : fs::path(NADINE_SOURCE_DIR);
  Child mesh = spawn({bin + "/nadine-demo", "--text", "--keep-running", "--domain", std::to_string(domain), "--bin-dir", bin,
                      "--config", (src / "configs/demo/robot.yaml").string(), "--scenario", (src / "configs/demo/bench_idle.yaml").string()},
                     {"NADINE_LLM_URL=" + url});
  if (!mesh.read_until("The robot stays up", nullptr, 120s)) {
    std::fprintf(stderr, "nadine-bench-e2e: the mesh did not come up\n");
    mesh.stop();
    llm.stop();
    s.failures = iterations;
    return s;
  }
  auto participant = nadine::dds::Participant::create(domain, "nadine-bench-e2e").value();
  namespace t = nadine::dds::topics;
  auto utterances = nadine::dds::Publisher<nadine::Utterance>::create(participant, t::kUtterance).value();
  auto people = nadine::dds::Publisher<nadine::UserState>::create(participant, t::kUserState).value();
  auto responses = nadine::dds::Subscriber<nadine::RobotResponse>::create(participant, t::kRobotResponse).value();
  auto audio = nadine::dds::Subscriber<nadine::AudioChunk>::create(participant, t::kAudioOut).value();
  auto status = nadine::dds::Subscriber<nadine::AgentStatus>::create(participant, t::kAgentStatus).value();
  utterances->wait_for_matched(1, 30s);
  people->wait_for_matched(1, 30s);
  responses->wait_for_matched(1, 30s);
  audio->wait_for_matched(1, 30s);

  const std::string user = "u-bench";
  nadine::UserState p;
  p.user_id(user);
  p.present(true);
  p.name("");
  p.emotion("neutral");
  p.is_active_user(true);
  p.last_seen(nadine::wall_clock_now());
  p.stamp(nadine::SystemClock::instance().now());
  people->write(p);
  // The greeting: let it be spoken to the end before timing turns.
  auto wait_idle = [&](std::chrono::seconds timeout) {
    return status->wait_for([](const nadine::AgentStatus& a) { return a.state().to_string() == "idle"; }, timeout).has_value();
  };
  responses->wait_for([&](const nadine::RobotResponse& r) { return r.user_id().to_string() == user && r.is_last_segment(); }, 20s);
  wait_idle(30s);

  std::mt19937 rng(7);
  const std::vector<std::string> lines = {"I grow tomatoes in my garden.", "My garden gets a lot of sun in the afternoon.",
                                          "Last week I planted basil next to the tomatoes.", "I water them every evening."};
  for (int i = 0; i < warmup + iterations; ++i) {
    while (responses->wait_next(0ms)) {
    }
    while (audio->wait_next(0ms)) {
    }
    while (status->wait_next(0ms)) {
    }
    nadine::Utterance u;
    std::ostringstream id;
    id << "bench-" << delay_ms << "-" << i << "-" << std::hex << rng();
    u.utterance_id(id.str());
    u.user_id(user);
    u.text(lines[static_cast<std::size_t>(i) % lines.size()]);
    u.confidence(1.0f);
    const nadine::Nanos now = nadine::SystemClock::instance().now();
    u.start(now);
    u.end(now);
    u.is_final(true);
    u.stamp(now);
    const auto t0 = SteadyClock::now();
    utterances->write(u);
    std::string response_id;
    SteadyClock::time_point t_first{}, t_audio{};
    std::optional<nadine::RobotResponse> last;
    const auto end = t0 + 30s;
    while (SteadyClock::now() < end && (!last || t_audio == SteadyClock::time_point{})) {
      if (auto r = responses->wait_next(1ms)) {
        if (r->utterance_id() != u.utterance_id()) continue;
        if (response_id.empty()) {
          t_first = SteadyClock::now();
          response_id = r->response_id();
        }
        if (r->is_last_segment()) last = *r;
      }
      while (auto a = audio->wait_next(0ms)) {
        if (!response_id.empty() && a->response_id() == response_id && t_audio == SteadyClock::time_point{}) t_audio = SteadyClock::now();
      }
    }
    const bool ok = last && t_audio != SteadyClock::time_point{};
    wait_idle(30s);
    if (i < warmup) continue;
    if (!ok) {
      ++s.failures;
      std::fprintf(stderr, "turn %d (\"%s\"): %s\n", i, u.text().c_str(),
                   response_id.empty() ? "no response within 30 s" : !last ? "no last segment within 30 s" : "no audio of the response");
      continue;
    }
    s.stage["utterance->first_segment"].push_back(ms(t0, t_first));
    s.stage["first_segment->first_audio"].push_back(ms(t_first, t_audio));
    s.stage["utterance->first_audio"].push_back(ms(t0, t_audio));
    s.stage["agent.retrieve_ms"].push_back(last->timings().retrieve_ms());
    s.stage["agent.contextualise_ms"].push_back(last->timings().contextualise_ms());
    s.stage["agent.first_token_ms"].push_back(last->timings().first_token_ms());
    s.stage["agent.total_ms"].push_back(last->timings().total_ms());
  }
  mesh.stop();
  llm.stop();
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  int iterations = 30, warmup = 3, domain = -1;
  bool json = false;
  std::string bin = self_dir();
  std::vector<int> delays = {0, 300};
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "%s needs a value\n%s", a.c_str(), kUsage);
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--iterations") iterations = std::atoi(value().c_str());
    else if (a == "--warmup") warmup = std::atoi(value().c_str());
    else if (a == "--domain") domain = std::atoi(value().c_str());
    else if (a == "--bin-dir") bin = value();
    else if (a == "--json") json = true;
    else if (a == "--delays") {
      delays.clear();
      std::stringstream ss(value());
      for (std::string d; std::getline(ss, d, ',');) delays.push_back(std::atoi(d.c_str()));
    } else if (a == "-h" || a == "--help") {
      std::printf("%s", kUsage);
      return 0;
    } else {
      std::fprintf(stderr, "unknown argument %s\n%s", a.c_str(), kUsage);
      return 2;
    }
  }
  if (iterations < 1 || iterations > 10000 || warmup < 0) {
    std::fprintf(stderr, "--iterations must be in [1, 10000], --warmup >= 0\n");
    return 2;
  }
  if (domain < 0) domain = nadine::dds::resolve_domain_id(0);
  signal(SIGPIPE, SIG_IGN);
  std::string json_out = "{\"iterations\": " + std::to_string(iterations) + ", \"runs\": [";
  int failures = 0;
  for (std::size_t d = 0; d < delays.size(); ++d) {
    const Samples s = run_delay(delays[d], iterations, warmup, domain, bin);
    failures += s.failures;
    std::printf("\nscripted LLM first token after %d ms: %d turns timed, %d failed\n", delays[d],
                static_cast<int>(s.stage.count("utterance->first_audio") ? s.stage.at("utterance->first_audio").size() : 0), s.failures);
    std::printf("  %-28s %9s %9s\n", "stage", "p50 ms", "p99 ms");
    json_out += std::string(d ? ", " : "") + "{\"first_token_ms\": " + std::to_string(delays[d]) + ", \"failed\": " + std::to_string(s.failures) + ", \"stages\": {";
    bool first = true;
    for (const auto& name : kStages) {
      auto it = s.stage.find(name);
      if (it == s.stage.end()) continue;
      const double p50 = percentile(it->second, 50), p99 = percentile(it->second, 99);
      std::printf("  %-28s %9.1f %9.1f\n", name.c_str(), p50, p99);
      char buf[160];
      std::snprintf(buf, sizeof(buf), "%s\"%s\": {\"p50\": %.2f, \"p99\": %.2f}", first ? "" : ", ", name.c_str(), p50, p99);
      json_out += buf;
      first = false;
    }
    json_out += "}}";
  }
  json_out += "]}";
  if (json) std::printf("%s\n", json_out.c_str());
  return failures == 0 ? 0 : 1;
}
