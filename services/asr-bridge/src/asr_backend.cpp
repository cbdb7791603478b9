#include "nadine/asr/asr_backend.h"

#include <algorithm>

#include "nadine/common/log.h"

namespace nadine::asr {

Result<Transcript> transcribe(AsrBackend& backend, const std::vector<float>& samples) {
  if (Status s = backend.begin_utterance(); !s) return s.error();
  constexpr std::size_t kBlock = 320;
  for (std::size_t at = 0; at < samples.size(); at += kBlock) {
    if (Status s = backend.feed(samples.data() + at, std::min(kBlock, samples.size() - at)); !s) {
      backend.cancel();
      return s.error();
    }
  }
  return backend.end_utterance();
}

std::string transcription_endpoint(const std::string& base_url) {
  std::string base = base_url;
  while (!base.empty() && base.back() == '/') base.pop_back();
  if (base.size() >= 3 && base.compare(base.size() - 3, 3, "/v1") == 0) return base + "/audio/transcriptions";
  return base + "/v1/audio/transcriptions";
}

namespace {

class TextBackend final : public AsrBackend {
 public:
  std::string name() const override { return "text"; }
  bool transcribes_audio() const override { return false; }
  Status begin_utterance() override { return {}; }
  Status feed(const float*, std::size_t) override { return {}; }
  Result<Transcript> end_utterance() override { return Transcript{"", 0.0, "text"}; }
  void cancel() override {}
};

class FallbackBackend final : public AsrBackend {
 public:
  FallbackBackend(std::unique_ptr<AsrBackend> primary, std::unique_ptr<AsrBackend> fallback, double cap)
      : primary_(std::move(primary)), fallback_(std::move(fallback)), cap_(cap) {}
  std::string name() const override { return primary_->name() + "+" + fallback_->name(); }
  Status begin_utterance() override {
    audio_.clear();
    return primary_->begin_utterance();
  }
  Status feed(const float* samples, std::size_t count) override {
    audio_.insert(audio_.end(), samples, samples + count);
    return primary_->feed(samples, count);
  }
  std::optional<std::string> partial() override { return primary_->partial(); }
  Result<Transcript> end_utterance() override {
    auto result = primary_->end_utterance();
    if (result) return result;
    log::warn("asr: {} failed ({}); using {}", primary_->name(), result.error().describe(), fallback_->name());
    auto backup = transcribe(*fallback_, audio_);
    audio_.clear();
    if (!backup) return result.error();
    backup->confidence = std::min(backup->confidence, cap_);
    backup->backend = fallback_->name() + " (fallback)";
    return backup;
  }
  void cancel() override {
    audio_.clear();
    primary_->cancel();
  }

 private:
  std::unique_ptr<AsrBackend> primary_, fallback_;
  double cap_;
  std::vector<float> audio_;
};

}  // namespace

std::unique_ptr<AsrBackend> make_text_backend() { return std::make_unique<TextBackend>(); }

std::unique_ptr<AsrBackend> make_fallback_backend(std::unique_ptr<AsrBackend> primary,
                                                  std::unique_ptr<AsrBackend> fallback, double confidence_cap) {
  return std::make_unique<FallbackBackend>(std::move(primary), std::move(fallback), confidence_cap);
}

}  // namespace nadine::asr
