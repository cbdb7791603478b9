#pragma once
// Speech-to-text behind one interface. Audio is 16 kHz mono (int16-scaled floats), fed while the
// user speaks, so a streaming recogniser (pocketsphinx) has little left to do at the end of turn;
// batch recognisers (HTTP) buffer and send the utterance at end_utterance().
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "nadine/common/result.h"

namespace nadine::asr {

constexpr std::uint32_t kAsrSampleRate = 16000;

struct Transcript {
  std::string text;
  double confidence = 0;  // 0..1; see each backend for what it means
  std::string backend;    // which backend produced it ("http", "pocketsphinx (fallback)", ...)
};

class AsrBackend {
 public:
  virtual ~AsrBackend() = default;
  virtual std::string name() const = 0;
  // False for the "text" backend: audio gives voice activity only, utterances come as typed text.
  virtual bool transcribes_audio() const { return true; }
  virtual Status begin_utterance() = 0;
  virtual Status feed(const float* samples, std::size_t count) = 0;
  // The best guess so far, where the backend can tell mid-utterance.
  virtual std::optional<std::string> partial() { return std::nullopt; }
  virtual Result<Transcript> end_utterance() = 0;
  virtual void cancel() = 0;
};

// One whole utterance through a backend (tests, benchmarks, the fallback path).
Result<Transcript> transcribe(AsrBackend& backend, const std::vector<float>& samples);

struct PocketsphinxConfig {
  std::string model_dir = "/usr/share/pocketsphinx/model/en-us";
  std::string hmm;          // acoustic model dir; "" = <model_dir>/en-us
  std::string lm;           // language model; "" = <model_dir>/en-us.lm.bin (unless jsgf is set)
  std::string dict;         // pronunciations; "" = <model_dir>/cmudict-en-us.dict
  std::string jsgf;         // a JSGF grammar instead of the language model (commands, tests)
  std::string extra_dict;   // project words, "word PH O NES" per line (robot names, ...)
  // The second (flat-lexicon) pass runs at the end of the turn over the whole utterance: on a
  // 4 s sentence it costs ~400 ms after the endpoint, against ~50 ms without it.
  bool fwdflat = false;
};

struct HttpAsrConfig {
  std::string url;                          // base URL; "" = $NADINE_ASR_URL, else http://127.0.0.1:8080
  std::string api_key_env = "OPENAI_API_KEY";  // the key is read from this variable, never logged
  std::string model = "whisper-1";
  std::string language = "en";              // "" = let the server detect it
  std::string prompt;
  std::string response_format = "json";     // json | verbose_json | text
  std::uint32_t timeout_ms = 10000;         // whole request
  std::uint32_t connect_timeout_ms = 2000;
  std::string fallback = "pocketsphinx";    // pocketsphinx | none: used when the request fails
  double fallback_confidence = 0.3;         // confidence is capped at this for fallback results
};

Result<std::unique_ptr<AsrBackend>> make_pocketsphinx_backend(const PocketsphinxConfig& config);
// `api_key` empty means no Authorization header (local whisper.cpp servers need none).
std::unique_ptr<AsrBackend> make_http_backend(const HttpAsrConfig& config, std::string api_key);
std::unique_ptr<AsrBackend> make_text_backend();
// Tries `primary`; when it fails, transcribes the same audio with `fallback`, confidence capped.
std::unique_ptr<AsrBackend> make_fallback_backend(std::unique_ptr<AsrBackend> primary,
                                                  std::unique_ptr<AsrBackend> fallback, double confidence_cap);

// The URL the HTTP backend posts to, from a base URL with or without "/v1".
std::string transcription_endpoint(const std::string& base_url);

}  // namespace nadine::asr
