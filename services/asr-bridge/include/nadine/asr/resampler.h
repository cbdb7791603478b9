#pragma once
// Streaming sample-rate conversion (windowed sinc, band-limited to the lower Nyquist) and
// down-mixing, so 48 kHz multichannel capture feeds a 16 kHz mono recogniser. Output sample m is
// the signal at time m / out_rate since the first input: conversion adds latency, never a shift.
#include <cstdint>
#include <vector>

namespace nadine::asr {

class Resampler {
 public:
  // `zero_crossings` per side of the kernel: 16 gives > 60 dB stop-band, plenty for speech.
  Resampler(std::uint32_t in_rate, std::uint32_t out_rate, int zero_crossings = 16);

  // Appends the output that `input` makes available to `output`.
  void process(const float* input, std::size_t count, std::vector<float>& output);
  void reset();
  std::uint32_t in_rate() const { return in_rate_; }
  std::uint32_t out_rate() const { return out_rate_; }

 private:
  float kernel(std::uint64_t phase, std::int64_t tap) const;

  std::uint32_t in_rate_, out_rate_;
  std::uint64_t step_num_ = 0;   // input advance per output = step_num_ / phases_
  std::uint64_t phases_ = 1;
  double cutoff_ = 1.0;          // relative to the input Nyquist
  int half_taps_ = 0;            // input samples on each side of the centre
  std::vector<float> table_;     // phases_ x (2 * half_taps_) when small enough, else computed
  std::vector<float> history_;   // input from absolute index base_
  std::uint64_t base_ = 0;
  std::uint64_t received_ = 0;
  std::uint64_t next_out_ = 0;
};

// One channel (`channel` >= 0) or the mean of all channels (`channel` < 0), as floats in int16 units.
void extract_mono(const std::int16_t* interleaved, std::size_t frames, std::uint16_t channels, int channel,
                  std::vector<float>& out);

}  // namespace nadine::asr
