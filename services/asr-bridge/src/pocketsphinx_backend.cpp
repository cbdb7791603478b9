// pocketsphinx 0.8+5prealpha (Debian 12), old API: cmd_ln_init + ps_init (toolchain.md §8).
#include <pocketsphinx.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "nadine/asr/asr_backend.h"
#include "nadine/common/log.h"

namespace nadine::asr {
namespace {

class PocketsphinxBackend final : public AsrBackend {
 public:
  PocketsphinxBackend(cmd_ln_t* config, ps_decoder_t* decoder) : config_(config), decoder_(decoder) {}
  ~PocketsphinxBackend() override {
    if (decoder_) ps_free(decoder_);
    if (config_) cmd_ln_free_r(config_);
  }
  std::string name() const override { return "pocketsphinx"; }

  Status begin_utterance() override {
    if (in_utterance_) ps_end_utt(decoder_);
    if (ps_start_utt(decoder_) < 0) return make_error(ErrorCode::kInternal, "pocketsphinx: ps_start_utt failed");
    in_utterance_ = true;
    return {};
  }

  Status feed(const float* samples, std::size_t count) override {
    if (!in_utterance_) return make_error(ErrorCode::kInvalidArgument, "pocketsphinx: feed outside an utterance");
    pcm_.resize(count);
    for (std::size_t i = 0; i < count; ++i)
      pcm_[i] = static_cast<int16>(std::clamp(std::lround(samples[i]), -32768L, 32767L));
    if (ps_process_raw(decoder_, pcm_.data(), count, FALSE, FALSE) < 0)
      return make_error(ErrorCode::kInternal, "pocketsphinx: ps_process_raw failed");
    return {};
  }

  std::optional<std::string> partial() override {
    if (!in_utterance_) return std::nullopt;
    int32 score = 0;
    const char* hyp = ps_get_hyp(decoder_, &score);
    return std::string(hyp ? hyp : "");
  }

  Result<Transcript> end_utterance() override {
    if (!in_utterance_) return make_error(ErrorCode::kInvalidArgument, "pocketsphinx: no utterance to end");
    in_utterance_ = false;
    if (ps_end_utt(decoder_) < 0) return make_error(ErrorCode::kInternal, "pocketsphinx: ps_end_utt failed");
    int32 score = 0;
    const char* hyp = ps_get_hyp(decoder_, &score);
    Transcript t;
    t.backend = name();
    t.text = hyp ? hyp : "";
    // Posterior probability of the best path in the lattice (1.0 = no competing hypothesis).
    const int32 log_prob = ps_get_prob(decoder_);
    t.confidence = std::clamp(logmath_exp(ps_get_logmath(decoder_), log_prob), 0.0, 1.0);
    return t;
  }

  void cancel() override {
    if (in_utterance_) ps_end_utt(decoder_);
    in_utterance_ = false;
  }

 private:
  cmd_ln_t* config_;
  ps_decoder_t* decoder_;
  bool in_utterance_ = false;
  std::vector<int16> pcm_;
};

std::string or_default(const std::string& value, const std::string& fallback) { return value.empty() ? fallback : value; }

}  // namespace

Result<std::unique_ptr<AsrBackend>> make_pocketsphinx_backend(const PocketsphinxConfig& c) {
  namespace fs = std::filesystem;
  const std::string hmm = or_default(c.hmm, c.model_dir + "/en-us");
  const std::string dict = or_default(c.dict, c.model_dir + "/cmudict-en-us.dict");
  const std::string lm = c.jsgf.empty() ? or_default(c.lm, c.model_dir + "/en-us.lm.bin") : "";
  for (const std::string& path : {hmm, dict, lm.empty() ? c.jsgf : lm}) {
    if (!fs::exists(path))
      return make_error(ErrorCode::kNotFound, "pocketsphinx: " + path + " does not exist (package pocketsphinx-en-us?)");
  }
  const char* fwdflat = c.fwdflat ? "yes" : "no";
  cmd_ln_t* config = c.jsgf.empty()
                         ? cmd_ln_init(nullptr, ps_args(), TRUE, "-hmm", hmm.c_str(), "-lm", lm.c_str(), "-dict",
                                       dict.c_str(), "-fwdflat", fwdflat, "-logfn", "/dev/null", nullptr)
                         : cmd_ln_init(nullptr, ps_args(), TRUE, "-hmm", hmm.c_str(), "-jsgf", c.jsgf.c_str(), "-dict",
                                       dict.c_str(), "-logfn", "/dev/null", nullptr);
  if (config == nullptr) return make_error(ErrorCode::kInvalidArgument, "pocketsphinx: the arguments were refused");
  ps_decoder_t* decoder = ps_init(config);
  if (decoder == nullptr) {
    cmd_ln_free_r(config);
    return make_error(ErrorCode::kInternal, "pocketsphinx: ps_init failed for model " + hmm);
  }
  auto backend = std::make_unique<PocketsphinxBackend>(config, decoder);
  if (!c.extra_dict.empty()) {
    std::ifstream in(c.extra_dict);
    if (!in) return make_error(ErrorCode::kNotFound, "pocketsphinx: cannot read extra_dict " + c.extra_dict);
    std::string line;
    int added = 0;
    while (std::getline(in, line)) {
      std::istringstream fields(line);
      std::string word, phone, phones;
      if (!(fields >> word) || word[0] == '#') continue;
      while (fields >> phone) phones += (phones.empty() ? "" : " ") + phone;
      if (phones.empty()) continue;
      if (ps_add_word(decoder, word.c_str(), phones.c_str(), TRUE) < 0)
        return make_error(ErrorCode::kMalformed, "pocketsphinx: cannot add '" + word + "' from " + c.extra_dict);
      ++added;
    }
    log::info("pocketsphinx: {} words added from {}", added, c.extra_dict);
  }
  return std::unique_ptr<AsrBackend>(std::move(backend));
}

}  // namespace nadine::asr
