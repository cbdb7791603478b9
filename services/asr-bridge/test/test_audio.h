#pragma once
// Test helpers: flite speech generated at test time, synthetic signals, a recording backend, and
// the pipeline driven by a WAV source on a manual clock.
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "nadine/asr/asr_pipeline.h"
#include "nadine/audio/wav_audio_source.h"
#include "nadine/audio/wav_file.h"

namespace nadine::asr::test {

// This process's scratch folder, removed when the process exits (ctest runs every case as a
// process of its own, so a folder per pid would otherwise pile up in /tmp).
inline std::filesystem::path scratch_dir() {
  struct Scratch {
    std::filesystem::path dir =
        std::filesystem::temp_directory_path() / ("nadine_asr_test_" + std::to_string(::getpid()));
    ~Scratch() {
      std::error_code ignored;
      std::filesystem::remove_all(dir, ignored);
    }
  };
  static const Scratch scratch;
  std::filesystem::create_directories(scratch.dir);
  return scratch.dir;
}

inline bool have_flite() { return std::system("command -v flite >/dev/null 2>&1 && command -v sox >/dev/null 2>&1") == 0; }

// `text` spoken by flite's voice, converted by sox to 16 kHz mono int16 (toolchain.md §8).
inline std::optional<audio::PcmAudio> flite_speech(const std::string& text, const std::string& voice = "slt") {
  static int counter = 0;
  const auto dir = scratch_dir();
  const auto raw = dir / ("flite_" + std::to_string(++counter) + ".wav");
  const auto out = dir / ("speech_" + std::to_string(counter) + ".wav");
  std::string quoted;
  for (char c : text) quoted += (c == '"' || c == '\\' || c == '$' || c == '`') ? std::string("\\") + c : std::string(1, c);
  const std::string cmd = "flite -voice " + voice + " -t \"" + quoted + "\" -o '" + raw.string() + "' && sox '" +
                          raw.string() + "' -r 16000 -c 1 -b 16 -e signed-integer '" + out.string() + "'";
  if (std::system(cmd.c_str()) != 0) return std::nullopt;
  auto audio = audio::read_wav_file(out);
  if (!audio) return std::nullopt;
  return std::move(audio).value();
}

inline void append_silence(audio::PcmAudio& a, double seconds) {
  a.samples.insert(a.samples.end(), static_cast<std::size_t>(seconds * a.format.sample_rate) * a.format.channels, 0);
}

inline void append(audio::PcmAudio& a, const audio::PcmAudio& b) { a.samples.insert(a.samples.end(), b.samples.begin(), b.samples.end()); }

// Seeded white noise at `dbfs` (RMS), mono.
inline void append_noise(audio::PcmAudio& a, double seconds, double dbfs, std::mt19937& rng) {
  std::normal_distribution<double> gauss(0.0, 32768.0 * std::pow(10.0, dbfs / 20.0));
  const std::size_t n = static_cast<std::size_t>(seconds * a.format.sample_rate);
  for (std::size_t i = 0; i < n; ++i)
    a.samples.push_back(static_cast<std::int16_t>(std::clamp(gauss(rng), -32768.0, 32767.0)));
}

// A backend that records what it is fed and answers with fixed text.
class RecordingBackend final : public AsrBackend {
 public:
  explicit RecordingBackend(std::string answer = "hello") : answer_(std::move(answer)) {}
  std::string name() const override { return "recording"; }
  Status begin_utterance() override {
    ++begun;
    fed.clear();
    return {};
  }
  Status feed(const float* s, std::size_t n) override {
    fed.insert(fed.end(), s, s + n);
    return {};
  }
  std::optional<std::string> partial() override { return "partial " + std::to_string(fed.size()); }
  Result<Transcript> end_utterance() override {
    ++ended;
    last_audio = fed;
    return Transcript{answer_, 0.9, name()};
  }
  void cancel() override {
    ++cancelled;
    fed.clear();
  }
  int begun = 0, ended = 0, cancelled = 0;
  std::vector<float> fed, last_audio;

 private:
  std::string answer_;
};

// Every event the pipeline emits while a WAV source plays `audio` as fast as possible.
struct Run {
  std::vector<VoiceActivityEvent> activity;
  std::vector<UtteranceEvent> finals, partials;
  // The stamp of the end of the chunk whose on_audio() produced each final utterance.
  std::vector<Nanos> final_emitted_at;
};

inline void collect(std::vector<AsrEvent>&& events, Run& run, Nanos now) {
  for (auto& e : events) {
    if (auto* va = std::get_if<VoiceActivityEvent>(&e)) run.activity.push_back(*va);
    if (auto* u = std::get_if<UtteranceEvent>(&e)) {
      if (u->is_final) {
        run.finals.push_back(*u);
        run.final_emitted_at.push_back(now);
      } else {
        run.partials.push_back(*u);
      }
    }
  }
}

// Plays `audio` through a WavAudioSource (fast pacing, chunk_ms) into `pipeline`. `before_chunk`
// may inject robot-speech or face events at chunk boundaries.
template <class BeforeChunk>
Run play(AsrPipeline& pipeline, const audio::PcmAudio& audio, BeforeChunk before_chunk, std::uint32_t chunk_ms = 20,
         Nanos start = 0) {
  ManualClock clock(start);
  audio::AudioSourceConfig sc;
  sc.mic_id = 0;
  sc.path = "test";
  sc.pacing = "fast";
  sc.chunk_ms = chunk_ms;
  sc.trailing_silence_ms = 0;
  audio::WavAudioSource source(sc, audio, clock, audio::advance_manual_clock(clock));
  Run run;
  if (!source.open()) return run;
  while (true) {
    auto chunk = source.read_chunk();
    if (!chunk || !chunk->has_value()) break;
    before_chunk(**chunk, run);
    collect(pipeline.on_audio(**chunk), run, (*chunk)->stamp + (*chunk)->duration());
  }
  collect(pipeline.flush(), run, pipeline.audio_time());
  return run;
}

inline Run play(AsrPipeline& pipeline, const audio::PcmAudio& audio) {
  return play(pipeline, audio, [](const audio::AudioChunk&, Run&) {});
}

}  // namespace nadine::asr::test
