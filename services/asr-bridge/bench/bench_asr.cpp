// nadine bench asr: real-time factor per backend and the delay from the end-of-turn silence to the
// final utterance. Speech is flite's (generated now into a temp dir) plus Debian's goforward.raw.
//
//   nadine-bench-asr [--backend pocketsphinx|http|text|all] [--http-url URL] [--realtime] [--partial-ms N]
//                    [--fwdflat yes|no] [--json]
//
// Fast mode feeds the audio as fast as the pipeline takes it: RTF = processing time / audio time,
// and the endpoint delay is the time spent in the on_audio() call that completes the end-of-turn
// silence (the call that publishes the utterance). --realtime paces the WAV on the system clock
// and measures, per utterance, emission time minus the time the deciding chunk became available.
// Without --http-url, "http" runs against a local replay server: the bridge's own overhead only.
#include <httplib.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <nlohmann/json.hpp>
#include <thread>

#include "../test/speech_corpus.h"
#include "../test/test_audio.h"
#include "nadine/asr/word_error_rate.h"
#include "nadine/common/log.h"

using namespace nadine;
using namespace nadine::asr;

namespace {

using SteadyClock = std::chrono::steady_clock;

double seconds_since(SteadyClock::time_point t0) {
  return std::chrono::duration<double>(SteadyClock::now() - t0).count();
}

struct Corpus {
  audio::PcmAudio stream;
  std::vector<std::string> references;
};

Corpus build_corpus() {
  Corpus c;
  c.stream.format = {16000, 1};
  std::mt19937 rng(17);
  test::append_noise(c.stream, 0.5, -65, rng);
  for (const auto& s : test::corpus_sentences()) {
    auto speech = test::flite_speech(s);
    if (!speech) {
      std::cerr << "flite/sox failed for '" << s << "'\n";
      std::exit(2);
    }
    test::append(c.stream, *speech);
    test::append_noise(c.stream, 1.2, -65, rng);
    c.references.push_back(s);
  }
  auto raw = audio::read_raw_file("/usr/share/pocketsphinx/test/data/goforward.raw", {16000, 1});
  if (raw) {
    test::append(c.stream, *raw);
    test::append_noise(c.stream, 1.2, -65, rng);
    c.references.push_back("go forward ten meters");
  }
  return c;
}

struct Figures {
  std::string backend;
  double audio_s = 0, processing_s = 0;
  std::vector<double> delays_ms;
  std::size_t utterances = 0;
  WordErrors errors;
  std::string note;
};

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t i = static_cast<std::size_t>(std::min<double>(v.size() - 1, p * (v.size() - 1) + 0.5));
  return v[i];
}

int g_partial_ms = -1;  // --partial-ms: override asr.partial_interval_ms
int g_fwdflat = -1;     // --fwdflat yes|no: override asr.pocketsphinx.fwdflat

Figures run_backend(const std::string& backend, const Corpus& corpus, const std::string& http_url, bool realtime) {
  Figures f;
  f.backend = backend;
  AsrConfig config;
  if (g_partial_ms >= 0) config.partial_interval_ms = static_cast<std::uint32_t>(g_partial_ms);
  if (g_fwdflat >= 0) config.pocketsphinx.fwdflat = g_fwdflat == 1;
  config.backend = backend;
  config.http.url = http_url;
  config.http.fallback = "none";
  auto made = AsrPipeline::create(config, "bench");
  if (!made) {
    f.note = made.error().describe();
    return f;
  }
  AsrPipeline& pipeline = **made;

  audio::AudioSourceConfig sc;
  sc.mic_id = 0;
  sc.path = "corpus";
  sc.pacing = realtime ? "realtime" : "fast";
  sc.trailing_silence_ms = 0;
  const Clock& clock = SystemClock::instance();
  audio::WavAudioSource source(sc, corpus.stream, clock, audio::sleep_on_system_clock());
  (void)source.open();
  std::vector<std::string> hyps;
  const auto t0 = SteadyClock::now();
  double busy = 0;
  while (true) {
    auto chunk = source.read_chunk();
    if (!chunk || !chunk->has_value()) break;
    // In real time, the chunk became available at stamp + duration (the source waited for that).
    const Nanos available = (*chunk)->stamp + (*chunk)->duration();
    const auto c0 = SteadyClock::now();
    auto events = pipeline.on_audio(**chunk);
    const double call_s = seconds_since(c0);
    busy += call_s;
    for (auto& e : events) {
      if (auto* u = std::get_if<UtteranceEvent>(&e); u && u->is_final) {
        hyps.push_back(u->text);
        f.delays_ms.push_back(realtime ? to_millis(clock.now() - available) : call_s * 1000.0);
      }
    }
  }
  for (auto& e : pipeline.flush())
    if (auto* u = std::get_if<UtteranceEvent>(&e); u && u->is_final) hyps.push_back(u->text);
  f.processing_s = realtime ? busy : seconds_since(t0);
  f.audio_s = corpus.stream.seconds();
  f.utterances = hyps.size();
  if (backend != "text") {
    for (std::size_t i = 0; i < corpus.references.size(); ++i) {
      const WordErrors e = word_errors(corpus.references[i], i < hyps.size() ? hyps[i] : "");
      f.errors.edits += e.edits;
      f.errors.reference_words += e.reference_words;
    }
  }
  return f;
}

// Answers every transcription request at once with a fixed text: isolates the bridge's overhead.
class LocalReplayServer {
 public:
  LocalReplayServer() {
    server_.Post("/v1/audio/transcriptions", [](const httplib::Request&, httplib::Response& res) {
      res.set_content(R"({"text": "replayed"})", "application/json");
    });
    port_ = server_.bind_to_any_port("127.0.0.1");
    thread_ = std::thread([this] { server_.listen_after_bind(); });
    while (!server_.is_running()) std::this_thread::yield();
  }
  ~LocalReplayServer() {
    server_.stop();
    thread_.join();
  }
  std::string url() const { return "http://127.0.0.1:" + std::to_string(port_); }

 private:
  httplib::Server server_;
  int port_ = 0;
  std::thread thread_;
};

}  // namespace

int main(int argc, char** argv) {
  std::string which = "all", http_url;
  bool json = false, realtime = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--backend" && i + 1 < argc) which = argv[++i];
    else if (a == "--http-url" && i + 1 < argc) http_url = argv[++i];
    else if (a == "--json") json = true;
    else if (a == "--realtime") realtime = true;
    else if (a == "--partial-ms" && i + 1 < argc) g_partial_ms = std::atoi(argv[++i]);
    else if (a == "--fwdflat" && i + 1 < argc) g_fwdflat = std::string(argv[++i]) == "yes" ? 1 : 0;
    else {
      std::cerr << "usage: nadine-bench-asr [--backend pocketsphinx|http|text|all] [--http-url URL] [--realtime] [--partial-ms N] [--fwdflat yes|no] [--json]\n";
      return 2;
    }
  }
  log::init("bench-asr", "warn");
  if (!test::have_flite()) {
    std::cerr << "nadine-bench-asr needs flite and sox (apt-get install flite sox)\n";
    return 2;
  }
  const Corpus corpus = build_corpus();
  std::unique_ptr<LocalReplayServer> replay;
  std::vector<std::string> backends = which == "all" ? std::vector<std::string>{"text", "pocketsphinx", "http"}
                                                     : std::vector<std::string>{which};
  nlohmann::json out = nlohmann::json::array();
  if (!json)
    std::printf("%zu utterances, %.1f s of audio, %s mode\n%-14s %8s %8s %8s %8s %6s  %s\n", corpus.references.size(),
                corpus.stream.seconds(), realtime ? "real-time" : "fast", "backend", "RTF", "delay50", "delay95",
                "delayMax", "WER%", "note");
  for (const auto& b : backends) {
    std::string url = http_url;
    std::string note;
    if (b == "http" && url.empty()) {
      if (!replay) replay = std::make_unique<LocalReplayServer>();
      url = replay->url();
      note = "local replay server (bridge overhead only; WER meaningless)";
    }
    Figures f = run_backend(b, corpus, url, realtime);
    if (note.empty()) note = f.note;
    const double rtf = f.audio_s > 0 ? f.processing_s / f.audio_s : 0;
    const double wer = 100.0 * f.errors.rate();
    if (json) {
      out.push_back({{"backend", b}, {"rtf", rtf}, {"audio_s", f.audio_s}, {"processing_s", f.processing_s},
                     {"utterances", f.utterances}, {"delay_ms_p50", percentile(f.delays_ms, 0.5)},
                     {"delay_ms_p95", percentile(f.delays_ms, 0.95)},
                     {"delay_ms_max", f.delays_ms.empty() ? 0 : *std::max_element(f.delays_ms.begin(), f.delays_ms.end())},
                     {"wer_percent", b == "text" ? nlohmann::json(nullptr) : nlohmann::json(wer)},
                     {"mode", realtime ? "realtime" : "fast"}, {"note", note}});
    } else {
      std::printf("%-14s %8.4f %7.1fms %7.1fms %7.1fms %6s  %s\n", b.c_str(), rtf, percentile(f.delays_ms, 0.5),
                  percentile(f.delays_ms, 0.95),
                  f.delays_ms.empty() ? 0.0 : *std::max_element(f.delays_ms.begin(), f.delays_ms.end()),
                  b == "text" ? "-" : std::to_string(wer).substr(0, 5).c_str(),
                  (note + (f.utterances ? "" : " (no utterances)")).c_str());
    }
  }
  if (json) std::cout << out.dump(2) << "\n";
  std::filesystem::remove_all(test::scratch_dir());
  return 0;
}
