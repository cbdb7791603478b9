// nadine bench asr: real-time factor per backend and the delay from the end-of-turn silence to the
// final utterance. Speech is flite's (generated now into a temp dir) plus Debian's goforward.raw.
//
//   nadine-bench-asr [--backend pocketsphinx|http|text|all] [--http-url URL] [--realtime] [--partial-ms N]
//                    [--fwdflat yes|no] [--aec on|off] [--echo] [--json]
//
// --aec sets asr.echo_cancel.mode (default: the config's, auto = on when built with WebRTC).
// --echo adds the robot: after every sentence it answers (flite "rms"), fed as the far end
// (speech/audio_out, 22.05 kHz, 60 ms ahead) and mixed into the microphone at gain 0.7, 30 ms late;
// with the canceller on, the answers must not become utterances (the gate is not told, so only the
// canceller keeps them out). The canceller's own CPU time and ERLE are printed when it runs.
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
  std::vector<float> far16;  // --echo: the robot's voice as played, 16 kHz, aligned with stream
};

bool g_echo = false;

void add_robot_answer(Corpus& c, std::mt19937& rng) {
  static const std::optional<audio::PcmAudio> answer = test::flite_speech("I see. Tell me more about that.", "rms");
  if (!answer) {
    std::cerr << "flite/sox failed for the robot's answer\n";
    std::exit(2);
  }
  const std::size_t at = c.stream.samples.size();
  c.far16.resize(at, 0.0f);
  for (auto v : answer->samples) c.far16.push_back(v);
  test::append_noise(c.stream, answer->seconds() + 1.2, -65, rng);
  c.far16.resize(c.stream.samples.size(), 0.0f);
  // The room: the answer reaches the microphone at gain 0.7, 30 ms late.
  constexpr std::size_t kDelay = 480;
  for (std::size_t i = at; i + kDelay < c.stream.samples.size() && i < at + answer->samples.size(); ++i)
    c.stream.samples[i + kDelay] = static_cast<std::int16_t>(
        std::clamp(c.stream.samples[i + kDelay] + 0.7 * c.far16[i], -32768.0, 32767.0));
}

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
    if (g_echo) add_robot_answer(c, rng);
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
std::string g_aec;      // --aec on|off: override asr.echo_cancel.mode

// The far end as animation-engine sends it: 22.05 kHz mono 20 ms chunks stamped with play time.
std::vector<audio::AudioChunk> far_chunks(const std::vector<float>& far16) {
  Resampler up(16000, 22050);
  std::vector<float> out;
  up.process(far16.data(), far16.size(), out);
  std::vector<audio::AudioChunk> chunks;
  for (std::size_t at = 0; at + 441 <= out.size(); at += 441) {
    audio::AudioChunk c;
    c.seq = chunks.size();
    c.stamp = static_cast<Nanos>(chunks.size()) * millis(20);  // relative; the caller adds the stream's origin
    c.sample_rate = 22050;
    for (std::size_t i = 0; i < 441; ++i)
      c.samples.push_back(static_cast<std::int16_t>(std::clamp(std::lround(out[at + i]), -32768L, 32767L)));
    chunks.push_back(std::move(c));
  }
  return chunks;
}

Figures run_backend(const std::string& backend, const Corpus& corpus, const std::string& http_url, bool realtime) {
  Figures f;
  f.backend = backend;
  AsrConfig config;
  if (g_partial_ms >= 0) config.partial_interval_ms = static_cast<std::uint32_t>(g_partial_ms);
  if (g_fwdflat >= 0) config.pocketsphinx.fwdflat = g_fwdflat == 1;
  if (!g_aec.empty()) config.echo_cancel.mode = g_aec;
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
  const auto far = far_chunks(corpus.far16);
  std::size_t next_far = 0, index = 0;
  Nanos origin = -1;
  const auto t0 = SteadyClock::now();
  double busy = 0;
  while (true) {
    auto chunk = source.read_chunk();
    if (!chunk || !chunk->has_value()) break;
    if (origin < 0) origin = (*chunk)->stamp;
    // The robot's audio arrives 60 ms (three chunks) before it plays.
    while (next_far < far.size() && next_far <= index + 3) {
      audio::AudioChunk c = far[next_far++];
      c.stamp += origin;
      pipeline.on_far_end(c);
    }
    ++index;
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
  if (auto* echo = pipeline.echo_canceller()) {
    const auto e = echo->stats();
    char line[200];
    std::snprintf(line, sizeof line, "AEC on, ERLE %s dB (webrtc %s)",
                  e.erle_db() ? std::to_string(*e.erle_db()).substr(0, 4).c_str() : "-",
                  e.webrtc_erle_db ? std::to_string(*e.webrtc_erle_db).c_str() : "-");
    f.note = line;
  } else {
    f.note = "AEC off";
  }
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
    else if (a == "--aec" && i + 1 < argc && (std::string(argv[i + 1]) == "on" || std::string(argv[i + 1]) == "off"))
      g_aec = argv[++i];
    else if (a == "--echo") g_echo = true;
    else {
      std::cerr << "usage: nadine-bench-asr [--backend pocketsphinx|http|text|all] [--http-url URL] [--realtime] [--partial-ms N] [--fwdflat yes|no] [--aec on|off] [--echo] [--json]\n";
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
    note = note.empty() ? f.note : note + "; " + f.note;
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
