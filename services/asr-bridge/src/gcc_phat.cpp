#include "nadine/asr/gcc_phat.h"

#include <algorithm>
#include <cmath>

#include "fft.h"

namespace nadine::asr {

using detail::Complex;

struct GccPhat::State {
  DirectionConfig config;
  std::uint32_t rate = 16000;
  std::size_t fft_size = 0;       // fixed by the first frame
  std::vector<Complex> sum;       // summed phase-only cross-spectrum, fft_size bins
  std::size_t frames = 0;
  std::vector<double> window;
  std::vector<Complex> left, right;
};

GccPhat::GccPhat(DirectionConfig config, std::uint32_t sample_rate) : state_(std::make_unique<State>()) {
  state_->config = config;
  state_->rate = sample_rate;
}
GccPhat::~GccPhat() = default;
GccPhat::GccPhat(GccPhat&&) noexcept = default;
GccPhat& GccPhat::operator=(GccPhat&&) noexcept = default;

double GccPhat::max_lag_samples() const {
  return state_->config.mic_spacing_m * state_->rate / state_->config.speed_of_sound_m_s;
}

std::size_t GccPhat::frames() const { return state_->frames; }

void GccPhat::reset() {
  std::fill(state_->sum.begin(), state_->sum.end(), Complex(0));
  state_->frames = 0;
}

void GccPhat::add_frame(const std::int16_t* interleaved, std::size_t frames, std::uint16_t channels) {
  State& s = *state_;
  const int l = s.config.left_channel, r = s.config.right_channel;
  if (frames == 0 || l >= channels || r >= channels) return;
  if (s.fft_size == 0) {
    // At least twice the frame, so the circular correlation does not wrap onto real lags.
    s.fft_size = detail::next_power_of_two(2 * frames);
    s.sum.assign(s.fft_size, Complex(0));
    s.window.resize(frames);
    for (std::size_t i = 0; i < frames; ++i)
      s.window[i] = 0.5 - 0.5 * std::cos(2 * M_PI * static_cast<double>(i) / static_cast<double>(frames));
  }
  if (frames * 2 > s.fft_size) frames = s.fft_size / 2;  // longer frames than the first: clip
  s.left.assign(s.fft_size, Complex(0));
  s.right.assign(s.fft_size, Complex(0));
  const std::size_t wn = s.window.size();
  for (std::size_t i = 0; i < frames; ++i) {
    const double w = i < wn ? s.window[i] : 0.0;
    s.left[i] = w * interleaved[i * channels + static_cast<std::size_t>(l)];
    s.right[i] = w * interleaved[i * channels + static_cast<std::size_t>(r)];
  }
  detail::fft(s.left, false);
  detail::fft(s.right, false);
  const double bin_hz = static_cast<double>(s.rate) / static_cast<double>(s.fft_size);
  const std::size_t lo = static_cast<std::size_t>(std::ceil(s.config.min_hz / bin_hz));
  const std::size_t hi = std::min(s.fft_size / 2, static_cast<std::size_t>(s.config.max_hz / bin_hz));
  for (std::size_t k = std::max<std::size_t>(lo, 1); k <= hi; ++k) {
    const Complex g = s.right[k] * std::conj(s.left[k]);
    const double mag = std::abs(g);
    if (mag < 1e-9) continue;
    s.sum[k] += g / mag;
  }
  ++s.frames;
}

std::optional<DirectionEstimate> GccPhat::estimate() const {
  const State& s = *state_;
  if (s.frames == 0 || s.fft_size == 0) return std::nullopt;
  const std::size_t p = static_cast<std::size_t>(std::max(1, s.config.interpolation));
  const std::size_t n = s.fft_size * p;
  // Zero-padding the (real signal's) spectrum interpolates R between whole-sample lags.
  std::vector<Complex> spectrum(n, Complex(0));
  for (std::size_t k = 1; k < s.fft_size / 2; ++k) {
    spectrum[k] = s.sum[k];
    spectrum[n - k] = std::conj(s.sum[k]);
  }
  detail::fft(spectrum, true);
  const double max_lag = max_lag_samples();
  const long window = static_cast<long>(std::ceil(max_lag * static_cast<double>(p)));
  auto at = [&](long lag) { return spectrum[static_cast<std::size_t>((lag + static_cast<long>(n)) % static_cast<long>(n))].real(); };
  long best = 0;
  double best_value = -1e300;
  for (long lag = -window; lag <= window; ++lag) {
    const double v = at(lag);
    if (v > best_value) {
      best_value = v;
      best = lag;
    }
  }
  // Confidence against the whole correlation: a coherent source stands far above it, diffuse
  // noise does not. (The physical window alone is too narrow to judge flatness.)
  double sum_abs = 0;
  for (const Complex& v : spectrum) sum_abs += std::abs(v.real());
  const double mean_abs = sum_abs / static_cast<double>(n);
  double offset = 0;
  const double y0 = at(best - 1), y1 = best_value, y2 = at(best + 1);
  const double denom = y0 - 2 * y1 + y2;
  if (std::abs(denom) > 1e-12) offset = std::clamp(0.5 * (y0 - y2) / denom, -0.5, 0.5);
  DirectionEstimate e;
  e.lag_samples = (static_cast<double>(best) + offset) / static_cast<double>(p);
  e.peak_ratio = mean_abs > 0 ? best_value / mean_abs : 0;
  e.frames = s.frames;
  if (e.peak_ratio < s.config.min_peak_ratio) return std::nullopt;
  const double sine = std::clamp(e.lag_samples / max_lag, -1.0, 1.0);
  double degrees = std::asin(sine) * 180.0 / M_PI;
  if (s.config.flip) degrees = -degrees;
  e.degrees = degrees + s.config.offset_deg;
  return e;
}

}  // namespace nadine::asr
