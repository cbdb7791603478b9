// GCC-PHAT on synthetic delayed stereo: theta = asin(c * tau / d) recovered within 10 degrees.
#include <catch2/catch.hpp>

#include <cmath>

#include "../src/fft.h"
#include "nadine/asr/gcc_phat.h"
#include "test_audio.h"

using namespace nadine;
using namespace nadine::asr;
using namespace nadine::asr::test;

namespace {

constexpr double kC = 343.0;

// Speech-band noise bursts (a stand-in for a voice: broadband, non-stationary), seeded.
std::vector<double> voice_like(std::size_t n, std::uint32_t rate, std::mt19937& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<double> s(n);
  double lp = 0, hp_prev = 0, hp = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double x = g(rng);
    lp += (x - lp) * 0.35;                 // gentle low-pass
    hp = 0.97 * (hp + lp - hp_prev);       // and high-pass: roughly 100 Hz .. 4 kHz
    hp_prev = lp;
    const double t = static_cast<double>(i) / rate;
    const double syllables = 0.55 + 0.45 * std::sin(2 * M_PI * 4.0 * t);  // 4 Hz envelope
    s[i] = hp * syllables;
  }
  return s;
}

// `signal` delayed by `delay` samples (fractional), by a phase ramp over the whole signal.
std::vector<double> delayed(const std::vector<double>& signal, double delay) {
  const std::size_t n = detail::next_power_of_two(signal.size() * 2);
  std::vector<detail::Complex> x(n, 0.0);
  for (std::size_t i = 0; i < signal.size(); ++i) x[i] = signal[i];
  detail::fft(x, false);
  for (std::size_t k = 0; k < n; ++k) {
    const double f = (k <= n / 2 ? static_cast<double>(k) : static_cast<double>(k) - static_cast<double>(n)) / n;
    x[k] *= std::polar(1.0, -2 * M_PI * f * delay);
  }
  detail::fft(x, true);
  std::vector<double> out(signal.size());
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = x[i].real();
  return out;
}

// A stereo pair for a far-field source at `degrees` (positive = robot's left: the left mic hears it
// first, the right channel is delayed).
audio::PcmAudio stereo_from(const std::vector<double>& source, double degrees, double spacing, std::uint32_t rate,
                            double peak_dbfs, double noise_dbfs, std::mt19937& rng) {
  const double lag = spacing * std::sin(degrees * M_PI / 180.0) / kC * rate;
  const std::vector<double> right = delayed(source, lag);
  double peak = 1e-9;
  for (double v : source) peak = std::max(peak, std::abs(v));
  const double gain = 32767.0 * std::pow(10.0, peak_dbfs / 20.0) / peak;
  std::normal_distribution<double> noise(0.0, 32768.0 * std::pow(10.0, noise_dbfs / 20.0));
  audio::PcmAudio a;
  a.format = {rate, 2};
  for (std::size_t i = 0; i < source.size(); ++i) {
    a.samples.push_back(static_cast<std::int16_t>(std::clamp(source[i] * gain + noise(rng), -32768.0, 32767.0)));
    a.samples.push_back(static_cast<std::int16_t>(std::clamp(right[i] * gain + noise(rng), -32768.0, 32767.0)));
  }
  return a;
}

std::optional<DirectionEstimate> estimate_over(const audio::PcmAudio& a, const DirectionConfig& config) {
  GccPhat gcc(config, a.format.sample_rate);
  const std::size_t chunk = a.format.sample_rate / 50;
  for (std::size_t f = 0; f + chunk <= a.frames(); f += chunk) gcc.add_frame(a.samples.data() + f * 2, chunk, 2);
  return gcc.estimate();
}

}  // namespace

TEST_CASE("GCC-PHAT finds the direction of a voice-like source at 48 kHz within 10 degrees", "[gcc_phat]") {
  std::mt19937 rng(42);
  DirectionConfig config;
  config.mic_spacing_m = 0.20;
  const auto source = voice_like(48000, 48000, rng);  // 1 s
  for (double angle : {-70.0, -45.0, -20.0, 0.0, 15.0, 30.0, 60.0}) {
    const auto pair = stereo_from(source, angle, config.mic_spacing_m, 48000, -6, -50, rng);
    const auto e = estimate_over(pair, config);
    INFO("angle " << angle);
    REQUIRE(e.has_value());
    CHECK(std::abs(e->degrees - angle) <= 10.0);
    CHECK(e->frames == 50);
  }
}

TEST_CASE("GCC-PHAT recovers whole-sample delays of 0-9 samples at 16 kHz, d = 0.2 m", "[gcc_phat]") {
  std::mt19937 rng(3);
  DirectionConfig config;
  config.mic_spacing_m = 0.20;
  const auto source = voice_like(16000, 16000, rng);
  const double max_lag = 0.20 * 16000 / kC;  // 9.33 samples
  for (int k = 0; k <= 9; ++k) {
    const double expected = std::asin(k / max_lag) * 180 / M_PI;
    const auto pair = stereo_from(source, expected, config.mic_spacing_m, 16000, -6, -50, rng);
    const auto e = estimate_over(pair, config);
    INFO("delay " << k << " samples, " << expected << " deg");
    REQUIRE(e.has_value());
    CHECK(e->lag_samples == Approx(k).margin(0.35));
    CHECK(std::abs(e->degrees - expected) <= 10.0);
  }
}

TEST_CASE("the sign, flip and offset settings orient the angle", "[gcc_phat]") {
  std::mt19937 rng(5);
  DirectionConfig config;
  const auto source = voice_like(48000, 48000, rng);
  const auto pair = stereo_from(source, 40, config.mic_spacing_m, 48000, -6, -50, rng);
  config.flip = true;
  config.offset_deg = 5;
  const auto e = estimate_over(pair, config);
  REQUIRE(e.has_value());
  CHECK(e->degrees == Approx(-35).margin(10));
}

TEST_CASE("uncorrelated noise on the two microphones gives no direction", "[gcc_phat]") {
  std::mt19937 rng(11);
  std::normal_distribution<double> g(0.0, 3000.0);
  audio::PcmAudio a;
  a.format = {48000, 2};
  for (int i = 0; i < 48000 * 2; ++i) a.samples.push_back(static_cast<std::int16_t>(g(rng)));
  DirectionConfig config;
  CHECK_FALSE(estimate_over(a, config).has_value());
}

TEST_CASE("the pipeline reports the utterance's direction on flite speech", "[gcc_phat][pipeline]") {
  if (!have_flite()) {
    WARN("skipped: flite or sox is not installed");
    return;
  }
  auto speech = flite_speech("Where do you come from");
  REQUIRE(speech.has_value());
  // flite speaks at 16 kHz; upsample the voice to 48 kHz for the pair, as direction capture does.
  Resampler up(16000, 48000);
  std::vector<float> in(speech->samples.begin(), speech->samples.end()), out;
  up.process(in.data(), in.size(), out);
  std::vector<double> source(48000 / 2, 0.0);  // 0.5 s of silence first
  source.insert(source.end(), out.begin(), out.end());
  source.insert(source.end(), 48000, 0.0);
  std::mt19937 rng(9);
  for (double angle : {-50.0, 25.0}) {
    AsrConfig c;
    c.partial_interval_ms = 0;
    c.direction.mic_spacing_m = 0.2;
    AsrPipeline pipeline(c, std::make_unique<RecordingBackend>("words"), std::make_unique<EnergyVad>(c.energy, 16000),
                         "dir");
    const Run run = play(pipeline, stereo_from(source, angle, 0.2, 48000, -3, -60, rng));
    INFO("angle " << angle);
    REQUIRE(run.finals.size() == 1);
    REQUIRE(run.finals[0].direction_deg.has_value());
    CHECK(std::abs(*run.finals[0].direction_deg - angle) <= 10.0);
    REQUIRE(run.activity.size() == 2);
    REQUIRE(run.activity[1].direction_deg.has_value());
  }
}
