// nadine-bench-turn-taking (`nadine bench turn-taking`): end of speech -> first robot audio, and
// how often a turn is cut inside a mid-sentence pause, for the fixed and the adaptive end of turn,
// each with and without the speculative start, in one run.
//
// 1. The corpus is built now with flite (voice slt) and seeded: complete sentences; sentences
//    with a phrase-boundary pause (flite's comma pause stretched to 300-700 ms); and trailing
//    conjunctions ("I grow tomatoes and" + 300-700 ms + "peppers in my garden."). The true end of
//    speech of each item is where its last voiced 10 ms frame ends (from the waveform).
// 2. asr-bridge's pipeline (pocketsphinx, energy VAD, as configs/default.yaml) hears the corpus
//    once with `endpoint.mode: fixed` (600 ms) and once with `adaptive`, both with `speculative`
//    on, in this process. Each tentative / cancelled / confirmed utterance is placed at the audio
//    time of the chunk that produced it plus the CPU time that call took. A turn is cut off when a
//    confirmed final ends before the item's true end of speech.
// 3. For every delay of the scripted LLM's first token (--delays), the mesh comes up
//    (`nadine-demo --keep-running`, like bench e2e) and each item that was not cut off is
//    replayed: at t0 (the end of speech) the bench publishes on perception/utterance what the
//    bridge published, at t0 + its offset: the confirmed final only (no speculation), or every
//    tentative / cancelled / confirmed one (speculative). First robot audio = the play stamp of
//    the first speech/audio_out chunk of the answer (when it is heard), on the same monotonic clock.
#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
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

#include "nadine/asr/asr_config.h"
#include "nadine/asr/asr_pipeline.h"
#include "nadine/audio/wav_file.h"
#include "bench_child.h"
#include "nadine/common/clock.h"
#include "nadine/common/log.h"
#include "nadine/dds/endpoint.h"
#include "nadine/dds/environment.h"

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using SteadyClock = std::chrono::steady_clock;
using nadine::Nanos;

namespace {

constexpr const char* kUsage =
    R"(usage: nadine-bench-turn-taking [--seed N] [--delays 0,300] [--domain N] [--bin-dir DIR] [--asr-only] [--json]
Builds a seeded flite corpus (complete sentences, mid-sentence pauses of 300-700 ms, trailing
conjunctions), runs asr-bridge's end of turn fixed (600 ms) and adaptive over it, and replays the
resulting utterances into the mesh for each scripted-LLM first-token delay: end of speech -> first
robot audio p50/p99 and the cut-off rate per mode. --asr-only skips the mesh.
)";

constexpr std::uint32_t kRate = 16000;

// ------------------------------------------------------------------ corpus

enum class Kind { kComplete, kPause, kTrailing };
const char* kind_name(Kind k) { return k == Kind::kComplete ? "complete" : k == Kind::kPause ? "pause" : "trailing"; }

struct Item {
  Kind kind;
  std::string text;
  std::vector<std::int16_t> samples;  // 16 kHz mono
  double pause_ms = 0;                // the mid-sentence pause (0 for complete sentences)
  Nanos true_end = 0;                 // end of the last voiced frame, from the item's start
};

std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::vector<std::int16_t> flite(const std::string& text, const fs::path& dir) {
  static int counter = 0;
  const fs::path raw = dir / ("f" + std::to_string(++counter) + ".wav");
  const fs::path out = dir / ("s" + std::to_string(counter) + ".wav");
  const std::string cmd = "flite -voice slt -t " + shell_quote(text) + " -o " + shell_quote(raw.string()) + " && sox " +
                          shell_quote(raw.string()) + " -r 16000 -c 1 -b 16 -e signed-integer " + shell_quote(out.string());
  if (std::system(cmd.c_str()) != 0) return {};
  auto audio = nadine::audio::read_wav_file(out);
  return audio ? audio->samples : std::vector<std::int16_t>{};
}

// 10 ms frames at or above -40 dBFS are voice.
std::vector<bool> voiced_frames(const std::vector<std::int16_t>& s) {
  std::vector<bool> v;
  for (std::size_t at = 0; at + 160 <= s.size(); at += 160) {
    double e = 0;
    for (std::size_t i = at; i < at + 160; ++i) e += static_cast<double>(s[i]) * s[i];
    const double dbfs = 10 * std::log10(e / 160 / (32768.0 * 32768.0) + 1e-12);
    v.push_back(dbfs >= -40);
  }
  return v;
}

std::vector<std::int16_t> trim(const std::vector<std::int16_t>& s) {
  const auto v = voiced_frames(s);
  const auto first = std::find(v.begin(), v.end(), true);
  const auto last = std::find(v.rbegin(), v.rend(), true);
  if (first == v.end()) return {};
  const std::size_t a = static_cast<std::size_t>(first - v.begin()) * 160;
  const std::size_t b = (v.size() - static_cast<std::size_t>(last - v.rbegin())) * 160;
  return {s.begin() + static_cast<std::ptrdiff_t>(a), s.begin() + static_cast<std::ptrdiff_t>(b)};
}

Nanos last_voice_end(const std::vector<std::int16_t>& s) {
  const auto v = voiced_frames(s);
  const auto last = std::find(v.rbegin(), v.rend(), true);
  return static_cast<Nanos>(v.size() - static_cast<std::size_t>(last - v.rbegin())) * 10'000'000;
}

// flite's pause at the comma: the longest unvoiced run well inside the sentence, stretched to `ms`.
bool stretch_comma_pause(std::vector<std::int16_t>& s, double ms) {
  const auto v = voiced_frames(s);
  std::size_t best_start = 0, best_len = 0;
  for (std::size_t i = v.size() / 8; i < v.size() * 7 / 8;) {
    if (v[i]) {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j < v.size() && !v[j]) ++j;
    if (j - i > best_len) {
      best_len = j - i;
      best_start = i;
    }
    i = j;
  }
  if (best_len < 3) return false;
  const std::size_t want = static_cast<std::size_t>(ms / 10.0);
  if (want <= best_len) return true;
  s.insert(s.begin() + static_cast<std::ptrdiff_t>((best_start + best_len / 2) * 160), (want - best_len) * 160, 0);
  return true;
}

std::vector<Item> build_corpus(std::mt19937& rng, const fs::path& dir) {
  const std::vector<std::string> complete = {
      "Where do you live?",          "I grow tomatoes in my garden.", "What is the weather like today?",
      "My name is Peter.",           "Can you tell me a joke?",       "I had a very long day at work.",
      "Do you like music?",          "Thank you very much."};
  const std::vector<std::string> pauses = {
      "When I was young, I lived in Paris.",         "If it rains tomorrow, we will stay at home.",
      "After lunch, I usually take a walk.",         "My sister, who lives in London, is a doctor.",
      "Last summer, we went to the beach.",          "To be honest, I prefer tea.",
      "In the morning, I drink coffee.",             "Before I forget, my name is Anna."};
  const std::vector<std::pair<std::string, std::string>> trailing = {
      {"I grow tomatoes and", "peppers in my garden."}, {"I stayed at home because", "it was raining."},
      {"I like my job but", "it is very busy."},         {"We could go to the park or", "stay at home."},
      {"It was late so", "I went to bed."},              {"I went to the market and", "bought some bread."},
      {"My brother is a teacher and", "my sister is a nurse."}, {"I would like to travel but", "I have no time."}};
  std::uniform_real_distribution<double> pause_ms(300, 700);
  std::vector<Item> items;
  for (const auto& t : complete) items.push_back({Kind::kComplete, t, trim(flite(t, dir)), 0, 0});
  for (const auto& t : pauses) {
    Item it{Kind::kPause, t, trim(flite(t, dir)), pause_ms(rng), 0};
    if (!stretch_comma_pause(it.samples, it.pause_ms)) it.samples.clear();
    items.push_back(std::move(it));
  }
  for (const auto& [a, b] : trailing) {
    Item it{Kind::kTrailing, a + " ... " + b, trim(flite(a, dir)), pause_ms(rng), 0};
    const auto second = trim(flite(b, dir));
    if (second.empty()) it.samples.clear();
    it.samples.insert(it.samples.end(), static_cast<std::size_t>(it.pause_ms / 1000.0 * kRate), 0);
    it.samples.insert(it.samples.end(), second.begin(), second.end());
    items.push_back(std::move(it));
  }
  for (auto& it : items) {
    if (it.samples.empty()) {
      std::fprintf(stderr, "nadine-bench-turn-taking: flite/sox failed for \"%s\"\n", it.text.c_str());
      std::exit(2);
    }
    it.true_end = last_voice_end(it.samples);
  }
  return items;
}

// ------------------------------------------------------------------ the bridge's end of turn

struct Published {
  std::string turn_state;  // tentative | cancelled | confirmed
  std::string text;
  Nanos at = 0;            // from the true end of speech (negative: before it)
  Nanos end = 0;           // the utterance's end stamp, from the true end of speech
  std::string reason;
};

struct Heard {
  std::vector<Published> events;
  bool cut = false;        // a confirmed final ended before the true end of speech
  bool missed = false;     // no confirmed final at all
  Nanos final_at = 0;      // the first confirmed final, from the true end of speech
};

std::vector<Heard> hear(const std::vector<Item>& items, const std::string& mode, std::string* error) {
  nadine::asr::AsrConfig config;
  config.end_of_turn.mode = mode;
  config.end_of_turn.speculative = true;
  config.echo_cancel.mode = "off";  // no robot voice in this corpus
  auto made = nadine::asr::AsrPipeline::create(config, "tt-" + mode);
  if (!made) {
    *error = made.error().describe();
    return {};
  }
  auto& pipeline = **made;
  // One stream: 1.5 s of room noise before each item, 3 s after, so every turn ends on its own.
  std::mt19937 noise_rng(99);
  std::normal_distribution<double> noise(0, 32768.0 * std::pow(10.0, -65 / 20.0));
  std::vector<Heard> heard(items.size());
  std::uint64_t seq = 0;
  Nanos t = 0;
  const std::size_t chunk = kRate / 50;
  for (std::size_t i = 0; i < items.size(); ++i) {
    std::vector<std::int16_t> audio(static_cast<std::size_t>(1.5 * kRate), 0);
    audio.insert(audio.end(), items[i].samples.begin(), items[i].samples.end());
    audio.resize(audio.size() + 3 * kRate, 0);
    for (auto& s : audio) s = static_cast<std::int16_t>(std::clamp(s + noise(noise_rng), -32768.0, 32767.0));
    const Nanos item_start = t + static_cast<Nanos>(1.5 * 1e9);
    const Nanos true_end = item_start + items[i].true_end;
    for (std::size_t at = 0; at + chunk <= audio.size(); at += chunk) {
      nadine::audio::AudioChunk c;
      c.seq = seq++;
      c.stamp = t;
      c.sample_rate = kRate;
      c.samples.assign(audio.begin() + static_cast<std::ptrdiff_t>(at), audio.begin() + static_cast<std::ptrdiff_t>(at + chunk));
      t += c.duration();
      const auto started = SteadyClock::now();
      auto events = pipeline.on_audio(c);
      const Nanos cpu = std::chrono::duration_cast<std::chrono::nanoseconds>(SteadyClock::now() - started).count();
      for (auto& e : events) {
        auto* u = std::get_if<nadine::asr::UtteranceEvent>(&e);
        if (!u || u->turn_state.empty()) continue;
        Published p{u->turn_state, u->text, t + cpu - true_end, u->end - true_end, u->end_reason};
        Heard& h = heard[i];
        if (u->turn_state == "confirmed") {
          if (h.final_at == 0 && !h.cut) h.final_at = p.at;
          if (u->end < true_end - 100'000'000) h.cut = true;  // ended 100+ ms before the last word did
        }
        h.events.push_back(std::move(p));
      }
    }
  }
  for (auto& h : heard)
    h.missed = std::none_of(h.events.begin(), h.events.end(), [](const Published& p) { return p.turn_state == "confirmed"; });
  return heard;
}

// ------------------------------------------------------------------ the mesh (as bench e2e)

using nadine::demo::bench::Child;
using nadine::demo::bench::percentile;
using nadine::demo::bench::spawn;


std::string self_dir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? "." : exe.parent_path().string();
}

struct Variant {
  std::string name;
  std::size_t heard;  // index into the ASR runs
  bool speculative;
};

// First robot audio after the end of speech (ms), per variant, for one LLM delay.
std::map<std::string, std::vector<double>> replay(int delay_ms, int domain, const std::string& bin,
                                                  const std::vector<Variant>& variants,
                                                  const std::vector<std::vector<Heard>>& runs, int* failures) {
  std::map<std::string, std::vector<double>> out;
  // A short answer, so each turn is over soon; the first token after `delay_ms`.
  const std::string answer = R"({"response": "I see.", "emotion": {"label": "neutral", "intensity": 0.2, "cause": "none"}, "interaction_category": "small_talk", "gesture": "none"})";
  Child llm = spawn({bin + "/nadine-scripted-llm", "--port", "0", "--first-token-ms", std::to_string(delay_ms), "--reply", answer}, {});
  std::string line;
  if (!llm.read_until("listening on", &line, 10s)) {
    std::fprintf(stderr, "nadine-bench-turn-taking: nadine-scripted-llm did not start\n");
    llm.stop();
    ++*failures;
    return out;
  }
  const std::string url = line.substr(line.find("http://"), line.find_last_not_of("\r\n") - line.find("http://") + 1);
  const fs::path src = fs::exists("configs/demo/robot.yaml") ? fs::current_path() : fs::path(NADINE_SOURCE_DIR);
  Child mesh = spawn({bin + "/nadine-demo", "--text", "--keep-running", "--domain", std::to_string(domain), "--bin-dir", bin,
                      "--config", (src / "configs/demo/robot.yaml").string(), "--scenario",
                      (src / "configs/demo/bench_idle.yaml").string()},
                     {"NADINE_LLM_URL=" + url});
  if (!mesh.read_until("The robot stays up", nullptr, 120s)) {
    std::fprintf(stderr, "nadine-bench-turn-taking: the mesh did not come up\n");
    mesh.stop();
    llm.stop();
    ++*failures;
    return out;
  }
  auto participant = nadine::dds::Participant::create(domain, "nadine-bench-turn-taking").value();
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
  const std::string user = "u-turns";
  nadine::UserState p;
  p.user_id(user);
  p.present(true);
  p.emotion("neutral");
  p.is_active_user(true);
  p.last_seen(nadine::wall_clock_now());
  p.stamp(nadine::SystemClock::instance().now());
  people->write(p);
  auto wait_idle = [&](std::chrono::seconds timeout) {
    return status->wait_for([](const nadine::AgentStatus& a) { return a.state().to_string() == "idle"; }, timeout).has_value();
  };
  responses->wait_for([&](const nadine::RobotResponse& r) { return r.user_id().to_string() == user && r.is_last_segment(); }, 20s);
  wait_idle(30s);

  int counter = 0;
  for (const auto& variant : variants) {
    const auto& heard = runs[variant.heard];
    for (std::size_t i = 0; i < heard.size(); ++i) {
      const Heard& h = heard[i];
      if (h.cut || h.missed) continue;
      while (responses->wait_next(0ms)) {
      }
      while (audio->wait_next(0ms)) {
      }
      while (status->wait_next(0ms)) {
      }
      std::vector<const Published*> plan;
      for (const auto& e : h.events) {
        if (!variant.speculative && e.turn_state != "confirmed") continue;
        plan.push_back(&e);
        if (e.turn_state == "confirmed") break;
      }
      // Every utterance id of this item is new to the agent.
      const std::string id = "tt-" + std::to_string(delay_ms) + "-" + std::to_string(++counter);
      // t0 is the end of speech; events before it (none, in practice) go out at once.
      const Nanos t0 = nadine::SystemClock::instance().now() + 50'000'000;
      for (const Published* e : plan) {
        std::this_thread::sleep_until(SteadyClock::time_point(std::chrono::nanoseconds(std::max(t0 + e->at, t0))));
        nadine::Utterance u;
        u.utterance_id(id);
        u.user_id(user);
        u.text(e->text);
        u.confidence(0.5f);
        u.start(t0 - 1'000'000'000);
        u.end(t0 + e->end);
        u.is_final(e->turn_state == "confirmed");
        u.stamp(nadine::SystemClock::instance().now());
        u.turn_state(e->turn_state);
        utterances->write(u);
      }
      std::string response_id;
      Nanos first_audio = 0;
      const auto end = SteadyClock::now() + 20s;
      while (SteadyClock::now() < end && first_audio == 0) {
        if (auto r = responses->wait_next(1ms)) {
          if (r->utterance_id() == id && response_id.empty()) response_id = r->response_id();
        }
        while (auto a = audio->wait_next(0ms)) {
          if (!response_id.empty() && a->response_id() == response_id && first_audio == 0) first_audio = a->stamp();
        }
      }
      wait_idle(30s);
      if (first_audio == 0) {
        ++*failures;
        std::fprintf(stderr, "%s: no answer audio for \"%s\"\n", variant.name.c_str(), plan.back()->text.c_str());
        continue;
      }
      out[variant.name].push_back(nadine::to_millis(first_audio - t0));
    }
  }
  mesh.stop();
  llm.stop();
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  unsigned seed = 7;
  int domain = -1;
  bool json = false, asr_only = false;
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
    if (a == "--seed") seed = static_cast<unsigned>(std::strtoul(value().c_str(), nullptr, 10));
    else if (a == "--domain") domain = std::atoi(value().c_str());
    else if (a == "--bin-dir") bin = value();
    else if (a == "--json") json = true;
    else if (a == "--asr-only") asr_only = true;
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
  if (std::system("command -v flite >/dev/null 2>&1 && command -v sox >/dev/null 2>&1") != 0) {
    std::fprintf(stderr, "nadine-bench-turn-taking needs flite and sox (tools/packages.txt)\n");
    return 2;
  }
  if (domain < 0) domain = nadine::dds::resolve_domain_id(0);
  signal(SIGPIPE, SIG_IGN);
  nadine::log::set_level(nadine::log::Level::kWarn);
  const fs::path dir = fs::temp_directory_path() / ("nadine_bench_turns_" + std::to_string(getpid()));
  fs::create_directories(dir);
  std::mt19937 rng(seed);
  const std::vector<Item> items = build_corpus(rng, dir);
  fs::remove_all(dir);

  const std::vector<std::string> modes = {"fixed", "adaptive"};
  std::vector<std::vector<Heard>> runs;
  for (const auto& mode : modes) {
    std::string error;
    runs.push_back(hear(items, mode, &error));
    if (runs.back().empty()) {
      std::fprintf(stderr, "nadine-bench-turn-taking: asr pipeline: %s\n", error.c_str());
      return 2;
    }
  }
  std::printf("corpus: %zu items (seed %u): 8 complete, 8 with a 300-700 ms phrase pause, 8 trailing conjunctions\n",
              items.size(), seed);
  std::printf("\n%-10s %-9s %8s %10s %12s %14s\n", "mode", "kind", "cut off", "missed", "tentatives", "final p50 ms");
  std::string json_out = "{\"seed\": " + std::to_string(seed) + ", \"asr\": [";
  for (std::size_t m = 0; m < modes.size(); ++m) {
    int cut_total = 0, paused_total = 0;
    for (Kind kind : {Kind::kComplete, Kind::kPause, Kind::kTrailing}) {
      int n = 0, cut = 0, missed = 0, tentatives = 0;
      std::vector<double> finals;
      for (std::size_t i = 0; i < items.size(); ++i) {
        if (items[i].kind != kind) continue;
        const Heard& h = runs[m][i];
        ++n;
        cut += h.cut;
        missed += h.missed;
        for (const auto& e : h.events) tentatives += e.turn_state == "tentative";
        if (!h.cut && !h.missed) finals.push_back(nadine::to_millis(h.final_at));
      }
      if (kind != Kind::kComplete) {
        cut_total += cut;
        paused_total += n;
      }
      std::printf("%-10s %-9s %5d/%-2d %7d %12d %14.0f\n", modes[m].c_str(), kind_name(kind), cut, n, missed, tentatives,
                  percentile(finals, 50));
      char buf[256];
      std::snprintf(buf, sizeof(buf), "%s{\"mode\": \"%s\", \"kind\": \"%s\", \"items\": %d, \"cut\": %d, \"missed\": %d, \"final_p50_ms\": %.1f}",
                    json_out.back() == '[' ? "" : ", ", modes[m].c_str(), kind_name(kind), n, cut, missed, percentile(finals, 50));
      json_out += buf;
    }
    std::printf("%-10s cut-off rate (turns ended inside a mid-sentence pause): %d/%d = %.0f %%\n", modes[m].c_str(),
                cut_total, paused_total, 100.0 * cut_total / std::max(paused_total, 1));
  }
  json_out += "], \"replay\": [";
  std::printf("\nper item (mode: final after end of speech, reason):\n");
  for (std::size_t i = 0; i < items.size(); ++i) {
    std::printf("  %-9s %-52s", kind_name(items[i].kind), ("\"" + items[i].text + "\"").c_str());
    for (std::size_t m = 0; m < modes.size(); ++m) {
      const Heard& h = runs[m][i];
      // The decision that ended the turn: the last one, or the one that cut it ("text" heard then).
      std::string reason;
      for (const auto& e : h.events) {
        if (e.turn_state != "confirmed") continue;
        reason = h.cut ? "after \"" + e.text + "\": " + e.reason : e.reason;
        if (h.cut) break;
      }
      std::printf("  %s: %s (%s)", modes[m].c_str(),
                  h.cut ? "CUT" : h.missed ? "missed" : (std::to_string(static_cast<int>(nadine::to_millis(h.final_at))) + " ms").c_str(),
                  reason.c_str());
    }
    std::printf("\n");
  }
  int failures = 0;
  if (!asr_only) {
    const std::vector<Variant> variants = {{"fixed 600 ms", 0, false}, {"fixed + speculative", 0, true},
                                           {"adaptive", 1, false},     {"adaptive + speculative", 1, true}};
    for (std::size_t d = 0; d < delays.size(); ++d) {
      auto latencies = replay(delays[d], domain, bin, variants, runs, &failures);
      std::printf("\nscripted LLM first token after %d ms: end of speech -> first robot audio (play time)\n", delays[d]);
      std::printf("  %-24s %6s %9s %9s\n", "mode", "turns", "p50 ms", "p99 ms");
      for (const auto& v : variants) {
        const auto& l = latencies[v.name];
        std::printf("  %-24s %6zu %9.0f %9.0f\n", v.name.c_str(), l.size(), percentile(l, 50), percentile(l, 99));
        char buf[256];
        std::snprintf(buf, sizeof(buf), "%s{\"first_token_ms\": %d, \"mode\": \"%s\", \"turns\": %zu, \"p50\": %.1f, \"p99\": %.1f}",
                      json_out.back() == '[' ? "" : ", ", delays[d], v.name.c_str(), l.size(), percentile(l, 50), percentile(l, 99));
        json_out += buf;
      }
    }
  }
  json_out += "]}";
  if (json) std::printf("%s\n", json_out.c_str());
  return failures == 0 ? 0 : 1;
}
