// WebRTC's VAD as shipped by Debian (webrtc-audio-processing 0.3): the standalone WebRtcVad_*
// functions are exported but their header is not installed, so the public route is
// webrtc::AudioProcessing with only voice_detection() enabled, fed 10 ms frames.
#include "nadine/asr/voice_detector.h"

#ifdef NADINE_HAVE_WEBRTC_APM
#include <webrtc/modules/audio_processing/include/audio_processing.h>
#include <webrtc/modules/interface/module_common_types.h>

#include <algorithm>
#include <cmath>
#endif

namespace nadine::asr {

#ifdef NADINE_HAVE_WEBRTC_APM
namespace {

constexpr int kRate = 16000;
constexpr std::size_t kTenMs = kRate / 100;

class WebRtcVad final : public VoiceDetector {
 public:
  explicit WebRtcVad(webrtc::AudioProcessing* apm) : apm_(apm) {}
  ~WebRtcVad() override { delete apm_; }
  std::string name() const override { return "webrtc"; }

  bool is_speech(const float* samples, std::size_t count) override {
    bool voice = false;
    for (std::size_t at = 0; at + kTenMs <= count; at += kTenMs) {
      int16_t pcm[kTenMs];
      for (std::size_t i = 0; i < kTenMs; ++i)
        pcm[i] = static_cast<int16_t>(std::clamp(std::lround(samples[at + i]), -32768L, 32767L));
      frame_.UpdateFrame(0, 0, pcm, kTenMs, kRate, webrtc::AudioFrame::kNormalSpeech,
                         webrtc::AudioFrame::kVadUnknown, 1);
      if (apm_->ProcessStream(&frame_) == webrtc::AudioProcessing::kNoError)
        voice = voice || apm_->voice_detection()->stream_has_voice();
    }
    return voice;
  }
  void reset() override { apm_->Initialize(); }

 private:
  webrtc::AudioProcessing* apm_;
  webrtc::AudioFrame frame_;
};

}  // namespace

bool webrtc_vad_available() { return true; }

Result<std::unique_ptr<VoiceDetector>> make_webrtc_vad(int likelihood) {
  webrtc::AudioProcessing* apm = webrtc::AudioProcessing::Create();
  if (apm == nullptr) return make_error(ErrorCode::kInternal, "webrtc::AudioProcessing::Create failed");
  auto detector = std::make_unique<WebRtcVad>(apm);
  webrtc::VoiceDetection* vd = apm->voice_detection();
  const auto level = static_cast<webrtc::VoiceDetection::Likelihood>(std::clamp(likelihood, 0, 3));
  if (vd->Enable(true) != 0 || vd->set_likelihood(level) != 0 || vd->set_frame_size_ms(10) != 0)
    return make_error(ErrorCode::kInternal, "webrtc voice detection refused its settings");
  return std::unique_ptr<VoiceDetector>(std::move(detector));
}

#else

bool webrtc_vad_available() { return false; }

Result<std::unique_ptr<VoiceDetector>> make_webrtc_vad(int) {
  return make_error(ErrorCode::kUnavailable,
                    "this build has no WebRTC VAD (install libwebrtc-audio-processing-dev and re-run cmake)");
}

#endif

}  // namespace nadine::asr
