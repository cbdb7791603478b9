#pragma once
// Where a voice comes from, by GCC-PHAT on a microphone pair (perception.md §8):
//   R(tau) = IFFT( X_R X_L* / |X_R X_L*| ),  tau = argmax over |tau| <= d/c,  theta = asin(c tau / d)
// The phase-only cross-spectra of the utterance's speech frames are summed, then one inverse FFT
// (zero-padded for sub-sample lags, plus a parabolic fit) gives the utterance's direction.
// Convention (as perception/faces bearing_deg): positive degrees = to the robot's left, i.e. towards
// the left microphone, which then hears the voice first and the right channel lags.
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

namespace nadine::asr {

struct DirectionConfig {
  bool enabled = true;
  int left_channel = 0;       // the microphone on the robot's left
  int right_channel = 1;
  double mic_spacing_m = 0.20;
  double speed_of_sound_m_s = 343.0;
  double min_hz = 300.0;      // band of the PHAT sum: speech energy, without hum and hiss
  double max_hz = 4000.0;
  int interpolation = 8;      // zero-padding factor of the inverse FFT
  double min_peak_ratio = 3.0;  // peak over mean |R| (all lags) below which no direction is reported
  double offset_deg = 0.0;    // added last, to align with the camera's bearing
  bool flip = false;          // the pair is mounted right-to-left
};

struct DirectionEstimate {
  double degrees = 0;       // far-field angle, front/back ambiguous
  double lag_samples = 0;   // the right channel lags the left by this many samples (fractional)
  double peak_ratio = 0;    // confidence: peak height over the mean of |R| over all lags
  std::size_t frames = 0;   // frames summed
};

class GccPhat {
 public:
  GccPhat(DirectionConfig config, std::uint32_t sample_rate);
  ~GccPhat();
  GccPhat(GccPhat&&) noexcept;
  GccPhat& operator=(GccPhat&&) noexcept;

  // Adds one frame of interleaved audio (`channels` per frame), typically one 20 ms chunk.
  void add_frame(const std::int16_t* interleaved, std::size_t frames, std::uint16_t channels);
  // The direction of everything added since reset(); empty without frames or with too flat a peak.
  std::optional<DirectionEstimate> estimate() const;
  void reset();
  std::size_t frames() const;
  // The largest physical lag in samples (d * fs / c).
  double max_lag_samples() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace nadine::asr
