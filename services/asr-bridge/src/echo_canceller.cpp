// The queueing, resampling and bookkeeping of EchoCanceller, and its WebRTC binding (Debian's
// webrtc-audio-processing 0.3: webrtc::AudioProcessing with only echo_cancellation() enabled,
// AudioFrame int16 10 ms frames at 16 kHz, ProcessReverseStream for the far end then
// set_stream_delay_ms + ProcessStream for the microphone).
#include "nadine/asr/echo_canceller.h"

#include <algorithm>
#include <cmath>

#include "nadine/asr/voice_detector.h"

#ifdef NADINE_HAVE_WEBRTC_APM
#include <webrtc/common.h>
#include <webrtc/modules/audio_processing/include/audio_processing.h>
#include <webrtc/modules/interface/module_common_types.h>
#endif

namespace nadine::asr {

namespace {

std::int16_t to_pcm(float v) { return static_cast<std::int16_t>(std::clamp(std::lround(v), -32768L, 32767L)); }

double energy(const std::int16_t* s, std::size_t n) {
  double sum = 0;
  for (std::size_t i = 0; i < n; ++i) sum += static_cast<double>(s[i]) * s[i];
  return sum;
}

}  // namespace

std::optional<double> EchoCanceller::Stats::erle_db() const {
  if (active_frames == 0 || active_in_energy <= 0) return std::nullopt;
  return 10.0 * std::log10(active_in_energy / std::max(active_out_energy, 1e-3));
}

bool echo_cancellation_wanted(const EchoCancelConfig& config) {
  if (config.mode == "off") return false;
  if (config.mode == "on") return true;
  return echo_cancellation_available();
}

namespace {

// A stamp as a 16 kHz sample index, exact for stamps on the sample grid.
std::int64_t to_index(Nanos stamp) {
  return static_cast<std::int64_t>(std::llround(static_cast<long double>(stamp) * EchoCanceller::kSampleRate /
                                                kNanosPerSecond));
}

}  // namespace

void EchoCanceller::on_far_end(const audio::AudioChunk& chunk) {
  if (chunk.channels == 0 || chunk.sample_rate < 8000 || chunk.sample_rate > 192000 ||
      chunk.samples.size() % chunk.channels != 0)
    return;
  const bool by_stamp = config_.align == "stamps";
  const audio::AudioFormat format{chunk.sample_rate, chunk.channels};
  // A new format, or (stamps) a chunk that does not continue the last one, starts a new far-end
  // stream: the resampler's output sample 0 is then this chunk's first sample.
  const bool continues = far_resampler_ && format == far_format_ &&
                         (!by_stamp || std::llabs(chunk.stamp - far_next_stamp_) < millis(2));
  if (!continues) {
    far_resampler_ = std::make_unique<Resampler>(chunk.sample_rate, kSampleRate);
    far_format_ = format;
    far_stream_next_ = to_index(chunk.stamp);
  }
  far_next_stamp_ = chunk.stamp + chunk.duration();
  far_seen_ = true;
  extract_mono(chunk.samples.data(), chunk.frames(), chunk.channels, -1, far_mono_);
  far_16k_.clear();
  far_resampler_->process(far_mono_.data(), far_mono_.size(), far_16k_);
  if (!by_stamp) {
    far_.insert(far_.end(), far_16k_.begin(), far_16k_.end());
    trim_far_queue();
    return;
  }
  std::int64_t first = far_stream_next_;
  far_stream_next_ += static_cast<std::int64_t>(far_16k_.size());
  std::size_t skip = 0;
  if (far_.empty()) {
    far_head_ = first;
  } else {
    const std::int64_t tail = far_head_ + static_cast<std::int64_t>(far_.size());
    if (first > tail) {
      // A pause between two of the robot's segments: silence on the far-end time line.
      far_.insert(far_.end(), static_cast<std::size_t>(std::min<std::int64_t>(first - tail, kSampleRate * 10)), 0.0f);
      first = far_head_ + static_cast<std::int64_t>(far_.size());
    } else if (first < tail) {
      skip = static_cast<std::size_t>(std::min<std::int64_t>(tail - first, static_cast<std::int64_t>(far_16k_.size())));
    }
  }
  far_.insert(far_.end(), far_16k_.begin() + static_cast<std::ptrdiff_t>(skip), far_16k_.end());
  trim_far_queue();
}

void EchoCanceller::trim_far_queue() {
  const std::size_t limit = std::max<std::size_t>(kFrame, kSampleRate * config_.max_far_end_ms / 1000 / kFrame * kFrame);
  if (far_.size() <= limit) return;
  // Whole frames go, so the count matches what was lost.
  const std::size_t excess = std::min((far_.size() - limit + kFrame - 1) / kFrame * kFrame, far_.size());
  far_.erase(far_.begin(), far_.begin() + static_cast<std::ptrdiff_t>(excess));
  far_head_ += static_cast<std::int64_t>(excess);
  stats_.dropped_far_frames += excess / kFrame;
}

void EchoCanceller::reset_far_end() {
  stats_.dropped_far_frames += far_.size() / kFrame;
  far_.clear();
}

void EchoCanceller::skip_far_end(Nanos duration) {
  if (config_.align == "stamps") return;  // the stamps say what is due
  const auto frames = static_cast<std::size_t>(duration / (kNanosPerSecond / 100));
  const std::size_t n = std::min(frames * kFrame, far_.size() / kFrame * kFrame);
  far_.erase(far_.begin(), far_.begin() + static_cast<std::ptrdiff_t>(n));
  stats_.dropped_far_frames += n / kFrame;
}

void EchoCanceller::take_far_frame(std::int64_t at, std::int16_t* out) {
  std::fill(out, out + kFrame, std::int16_t{0});
  if (config_.align != "stamps") {
    if (far_.size() < kFrame) {
      ++stats_.silent_far_frames;
      return;
    }
    for (std::size_t i = 0; i < kFrame; ++i) out[i] = to_pcm(far_[i]);
    far_.erase(far_.begin(), far_.begin() + kFrame);
    ++stats_.far_end_frames;
    return;
  }
  // Audio that should have played before this frame came too late to meet its echo.
  if (!far_.empty() && far_head_ < at) {
    const auto late = static_cast<std::size_t>(std::min<std::int64_t>(at - far_head_, static_cast<std::int64_t>(far_.size())));
    far_.erase(far_.begin(), far_.begin() + static_cast<std::ptrdiff_t>(late));
    far_head_ += static_cast<std::int64_t>(late);
    stats_.dropped_far_frames += (late + kFrame - 1) / kFrame;
  }
  if (far_.empty() || far_head_ >= at + static_cast<std::int64_t>(kFrame)) {
    ++stats_.silent_far_frames;
    return;
  }
  const auto offset = static_cast<std::size_t>(far_head_ - at);  // the robot starts inside this frame
  const std::size_t n = std::min(kFrame - offset, far_.size());
  for (std::size_t i = 0; i < n; ++i) out[offset + i] = to_pcm(far_[i]);
  far_.erase(far_.begin(), far_.begin() + static_cast<std::ptrdiff_t>(n));
  far_head_ += static_cast<std::int64_t>(n);
  if (offset + n == kFrame && far_.empty()) far_head_ = at + static_cast<std::int64_t>(kFrame);
  ++stats_.far_end_frames;
}

void EchoCanceller::process(float* samples, std::size_t count, Nanos stamp) {
  std::int16_t far[kFrame], near[kFrame], before[kFrame];
  const std::int64_t first = to_index(stamp);
  for (std::size_t at = 0; at + kFrame <= count; at += kFrame) {
    take_far_frame(first + static_cast<std::int64_t>(at), far);
    float far_f[kFrame];
    std::copy(far, far + kFrame, far_f);
    last_far_active_ = frame_dbfs(far_f, kFrame) > config_.far_end_active_dbfs;

    for (std::size_t i = 0; i < kFrame; ++i) near[i] = before[i] = to_pcm(samples[at + i]);
    const bool ok = render(far, kFrame) && capture(near, kFrame);
    ++stats_.frames;
    if (!ok) {
      ++stats_.errors;
      continue;  // the frame passes unchanged
    }
    if (!last_far_active_ && ++far_silent_run_ == kPauseFrames) {
      // The robot paused: its next answer must prove the cancellation again before barge-in is
      // trusted (after a pause the first second of the robot's voice was cancelled poorly, and its
      // residue once opened a turn).
      converged_ = false;
      burst_active_frames_ = 0;
      recent_in_ = recent_out_ = 0;
    }
    if (last_far_active_) {
      far_silent_run_ = 0;
      ++burst_active_frames_;
      ++stats_.active_frames;
      const double e_in = energy(before, kFrame), e_out = energy(near, kFrame);
      stats_.active_in_energy += e_in;
      stats_.active_out_energy += e_out;
      constexpr double kSmoothing = 0.01;  // 100 frames: about 1 s of the robot's voice
      recent_in_ += kSmoothing * (e_in - recent_in_);
      recent_out_ += kSmoothing * (e_out - recent_out_);
      if (!converged_ && burst_active_frames_ >= 100 &&
          10.0 * std::log10((recent_in_ + 1.0) / (recent_out_ + 1.0)) >= config_.min_erle_db)
        converged_ = true;
    }
    for (std::size_t i = 0; i < kFrame; ++i) samples[at + i] = near[i];
  }
}

EchoCanceller::Stats EchoCanceller::stats() {
  library_metrics(stats_);
  return stats_;
}

#ifdef NADINE_HAVE_WEBRTC_APM

namespace {

class WebRtcEchoCanceller final : public EchoCanceller {
 public:
  WebRtcEchoCanceller(EchoCancelConfig config, webrtc::AudioProcessing* apm)
      : EchoCanceller(std::move(config)), apm_(apm) {}
  ~WebRtcEchoCanceller() override { delete apm_; }

 protected:
  bool render(const std::int16_t* far, std::size_t count) override {
    far_frame_.UpdateFrame(0, 0, far, count, kSampleRate, webrtc::AudioFrame::kNormalSpeech,
                           webrtc::AudioFrame::kVadUnknown, 1);
    return apm_->ProcessReverseStream(&far_frame_) == webrtc::AudioProcessing::kNoError;
  }
  bool capture(std::int16_t* near, std::size_t count) override {
    near_frame_.UpdateFrame(0, 0, near, count, kSampleRate, webrtc::AudioFrame::kNormalSpeech,
                            webrtc::AudioFrame::kVadUnknown, 1);
    apm_->set_stream_delay_ms(static_cast<int>(config().stream_delay_ms));
    if (apm_->ProcessStream(&near_frame_) != webrtc::AudioProcessing::kNoError) return false;
    std::copy(near_frame_.data_, near_frame_.data_ + count, near);
    return true;
  }
  void library_metrics(Stats& stats) override {
    webrtc::EchoCancellation* aec = apm_->echo_cancellation();
    webrtc::EchoCancellation::Metrics m;
    // Until WebRTC has seen enough far-end speech it reports -100 ("no value").
    if (aec->GetMetrics(&m) == webrtc::AudioProcessing::kNoError && m.echo_return_loss_enhancement.average > -100)
      stats.webrtc_erle_db = m.echo_return_loss_enhancement.average;
    int median = 0, stddev = 0;
    float poor = 0;
    if (aec->GetDelayMetrics(&median, &stddev, &poor) == webrtc::AudioProcessing::kNoError && median >= 0)
      stats.webrtc_delay_ms = median;
  }

 private:
  webrtc::AudioProcessing* apm_;
  webrtc::AudioFrame far_frame_, near_frame_;
};

}  // namespace

bool echo_cancellation_available() { return true; }

Result<std::unique_ptr<EchoCanceller>> EchoCanceller::create(const EchoCancelConfig& config) {
  webrtc::Config extra;
  extra.Set<webrtc::ExtendedFilter>(new webrtc::ExtendedFilter(config.extended_filter));
  extra.Set<webrtc::DelayAgnostic>(new webrtc::DelayAgnostic(config.delay_agnostic));
  webrtc::AudioProcessing* apm = webrtc::AudioProcessing::Create(extra);
  if (apm == nullptr) return make_error(ErrorCode::kInternal, "webrtc::AudioProcessing::Create failed");
  std::unique_ptr<EchoCanceller> self(new WebRtcEchoCanceller(config, apm));
  webrtc::EchoCancellation* aec = apm->echo_cancellation();
  const auto level = config.suppression == "low"    ? webrtc::EchoCancellation::kLowSuppression
                     : config.suppression == "high" ? webrtc::EchoCancellation::kHighSuppression
                                                    : webrtc::EchoCancellation::kModerateSuppression;
  if (aec->enable_drift_compensation(false) != 0 || aec->set_suppression_level(level) != 0 ||
      aec->enable_metrics(true) != 0 || aec->enable_delay_logging(true) != 0 || aec->Enable(true) != 0)
    return make_error(ErrorCode::kInternal, "webrtc echo cancellation refused its settings");
  return self;
}

#else

bool echo_cancellation_available() { return false; }

Result<std::unique_ptr<EchoCanceller>> EchoCanceller::create(const EchoCancelConfig&) {
  return make_error(ErrorCode::kUnavailable,
                    "asr.echo_cancel.mode is 'on' but this build has no echo canceller (install "
                    "libwebrtc-audio-processing-dev and re-run cmake, or set asr.echo_cancel.mode: off)");
}

#endif

}  // namespace nadine::asr
