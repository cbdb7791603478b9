#pragma once
// Text to speech: PCM plus the phoneme, word and mark events that time the visemes. The engine
// talks to the port; EspeakSynthesizer is the real one (libespeak-ng in synchronous mode, which
// never opens an audio device).
#include <nadine/common/result.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "nadine/animation/viseme.h"

namespace nadine::animation {

struct Prosody {
  std::string voice = "en-us";
  int rate_wpm = 175;    // espeak-ng words per minute, 80..450
  int pitch = 50;        // 0..100
  int pitch_range = 50;  // 0..100
  int volume = 100;      // 0..200
};

struct WordEvent {
  double start_ms = 0.0;
  int text_position = 0;  // 1-based offset into the input text
  int length = 0;
};

struct MarkEvent {
  double start_ms = 0.0;
  std::string name;
};

struct SynthesizedSpeech {
  int sample_rate = 22050;
  std::vector<std::int16_t> pcm;  // mono
  std::vector<PhonemeEvent> phonemes;
  std::vector<WordEvent> words;
  std::vector<MarkEvent> marks;
  double duration_ms() const { return pcm.empty() ? 0.0 : 1000.0 * static_cast<double>(pcm.size()) / sample_rate; }
};

class SpeechSynthesizer {
 public:
  virtual ~SpeechSynthesizer() = default;
  // Synthesises `text` whole. SSML is honoured when `ssml` is set (<speak>…, <mark name=…/>).
  virtual Result<SynthesizedSpeech> synthesize(const std::string& text, const Prosody& prosody, bool ssml) = 0;
};

// libespeak-ng. espeak-ng keeps global state, so every instance shares one initialised engine
// behind a process-wide mutex. `data_path` empty = the system's espeak-ng-data.
class EspeakSynthesizer final : public SpeechSynthesizer {
 public:
  static Result<std::unique_ptr<EspeakSynthesizer>> create(const std::string& data_path = "");
  Result<SynthesizedSpeech> synthesize(const std::string& text, const Prosody& prosody, bool ssml) override;
  int sample_rate() const { return sample_rate_; }

 private:
  explicit EspeakSynthesizer(int sample_rate) : sample_rate_(sample_rate) {}
  int sample_rate_;
};

}  // namespace nadine::animation
