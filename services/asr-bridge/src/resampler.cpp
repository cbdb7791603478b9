#include "nadine/asr/resampler.h"

#include <cmath>
#include <numeric>

namespace nadine::asr {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr std::size_t kMaxTable = 1u << 20;

double blackman(double x) {  // x in [-1, 1]
  if (x <= -1.0 || x >= 1.0) return 0.0;
  const double t = (x + 1.0) * 0.5;
  return 0.42 - 0.5 * std::cos(2 * kPi * t) + 0.08 * std::cos(4 * kPi * t);
}

}  // namespace

Resampler::Resampler(std::uint32_t in_rate, std::uint32_t out_rate, int zero_crossings)
    : in_rate_(in_rate), out_rate_(out_rate) {
  const std::uint64_t g = std::gcd(in_rate, out_rate);
  phases_ = out_rate / g;
  step_num_ = in_rate / g;
  cutoff_ = out_rate < in_rate ? 0.95 * out_rate / in_rate : 1.0;
  half_taps_ = static_cast<int>(std::ceil(zero_crossings / cutoff_));
  if (in_rate != out_rate && phases_ * 2u * static_cast<std::uint64_t>(half_taps_) <= kMaxTable) {
    table_.resize(phases_ * 2u * static_cast<std::size_t>(half_taps_));
    for (std::uint64_t p = 0; p < phases_; ++p)
      for (int k = -half_taps_ + 1; k <= half_taps_; ++k)
        table_[p * 2u * static_cast<std::size_t>(half_taps_) + static_cast<std::size_t>(k + half_taps_ - 1)] =
            kernel(p, k);
  }
}

void Resampler::reset() {
  history_.clear();
  base_ = received_ = next_out_ = 0;
}

// Weight of input tap floor(t) + tap for an output at t = floor(t) + phase / phases_.
float Resampler::kernel(std::uint64_t phase, std::int64_t tap) const {
  const double x = static_cast<double>(tap) - static_cast<double>(phase) / static_cast<double>(phases_);
  const double arg = cutoff_ * x;
  const double sinc = std::abs(arg) < 1e-12 ? 1.0 : std::sin(kPi * arg) / (kPi * arg);
  return static_cast<float>(cutoff_ * sinc * blackman(x / half_taps_));
}

void Resampler::process(const float* input, std::size_t count, std::vector<float>& output) {
  if (in_rate_ == out_rate_) {
    output.insert(output.end(), input, input + count);
    return;
  }
  history_.insert(history_.end(), input, input + count);
  received_ += count;
  const std::size_t span = 2u * static_cast<std::size_t>(half_taps_);
  while (true) {
    const std::uint64_t pos_num = next_out_ * step_num_;
    const std::uint64_t centre = pos_num / phases_;
    const std::uint64_t phase = pos_num % phases_;
    if (centre + static_cast<std::uint64_t>(half_taps_) >= received_) break;  // needs future input
    double acc = 0.0;
    for (int k = -half_taps_ + 1; k <= half_taps_; ++k) {
      const std::int64_t index = static_cast<std::int64_t>(centre) + k;
      if (index < static_cast<std::int64_t>(base_)) continue;  // before the stream: silence
      const float w = table_.empty() ? kernel(phase, k)
                                     : table_[phase * span + static_cast<std::size_t>(k + half_taps_ - 1)];
      acc += static_cast<double>(w) * history_[static_cast<std::size_t>(index - static_cast<std::int64_t>(base_))];
    }
    output.push_back(static_cast<float>(acc));
    ++next_out_;
  }
  // Drop input no future output can reach.
  const std::uint64_t next_centre = next_out_ * step_num_ / phases_;
  const std::uint64_t keep_from = next_centre > static_cast<std::uint64_t>(half_taps_) ? next_centre - half_taps_ : 0;
  if (keep_from > base_ + 4096) {
    history_.erase(history_.begin(), history_.begin() + static_cast<std::ptrdiff_t>(keep_from - base_));
    base_ = keep_from;
  }
}

void extract_mono(const std::int16_t* interleaved, std::size_t frames, std::uint16_t channels, int channel,
                  std::vector<float>& out) {
  out.resize(frames);
  if (channel >= 0) {
    for (std::size_t f = 0; f < frames; ++f) out[f] = interleaved[f * channels + static_cast<std::size_t>(channel)];
    return;
  }
  for (std::size_t f = 0; f < frames; ++f) {
    float sum = 0;
    for (std::uint16_t c = 0; c < channels; ++c) sum += interleaved[f * channels + c];
    out[f] = sum / channels;
  }
}

}  // namespace nadine::asr
