// Resampler, energy VAD, word error rate.
#include <catch2/catch.hpp>

#include <cmath>

#include "nadine/asr/resampler.h"
#include "nadine/asr/voice_detector.h"
#include "nadine/asr/word_error_rate.h"
#include "test_audio.h"

using namespace nadine::asr;

namespace {
std::vector<float> sine(double hz, double rate, std::size_t n, double amp = 10000) {
  std::vector<float> s(n);
  for (std::size_t i = 0; i < n; ++i) s[i] = static_cast<float>(amp * std::sin(2 * M_PI * hz * i / rate));
  return s;
}
double rms(const std::vector<float>& s, std::size_t from, std::size_t to) {
  double sum = 0;
  for (std::size_t i = from; i < to; ++i) sum += double(s[i]) * s[i];
  return std::sqrt(sum / double(to - from));
}
}  // namespace

TEST_CASE("48 kHz to 16 kHz keeps a 1 kHz tone, in phase, and removes a 10 kHz one", "[resampler]") {
  Resampler r(48000, 16000);
  std::vector<float> out;
  const auto in = sine(1000, 48000, 48000);
  for (std::size_t at = 0; at < in.size(); at += 960) r.process(in.data() + at, 960, out);  // 20 ms chunks
  REQUIRE(out.size() >= 15900);
  REQUIRE(out.size() <= 16000);
  const auto expected = sine(1000, 16000, out.size());
  double err = 0;
  for (std::size_t i = 1000; i < out.size() - 100; ++i) err = std::max(err, double(std::abs(out[i] - expected[i])));
  CHECK(err < 50);  // < 0.5 % of the amplitude: no shift, no ripple worth the name

  Resampler r2(48000, 16000);
  std::vector<float> out2;
  const auto high = sine(10000, 48000, 48000);
  r2.process(high.data(), high.size(), out2);
  CHECK(rms(out2, 1000, out2.size() - 100) < 10000 * 0.01);  // at least 40 dB down
}

TEST_CASE("44.1 kHz converts to 16 kHz with the right length and level", "[resampler]") {
  Resampler r(44100, 16000);
  std::vector<float> out;
  const auto in = sine(440, 44100, 44100);
  r.process(in.data(), in.size(), out);
  CHECK(out.size() == Approx(16000).margin(20));
  CHECK(rms(out, 1000, out.size() - 100) == Approx(10000 / std::sqrt(2.0)).epsilon(0.01));
}

TEST_CASE("down-mixing takes one channel or the mean", "[resampler]") {
  const std::int16_t stereo[] = {100, 300, -50, 50};
  std::vector<float> out;
  extract_mono(stereo, 2, 2, 1, out);
  CHECK(out == std::vector<float>{300, 50});
  extract_mono(stereo, 2, 2, -1, out);
  CHECK(out == std::vector<float>{200, 0});
}

TEST_CASE("the energy VAD's floor follows the room and speech stands out of it", "[vad]") {
  EnergyVad vad(EnergyVadConfig{}, 16000);
  std::mt19937 rng(1);
  auto frame_at = [&](double dbfs) {
    std::normal_distribution<double> g(0.0, 32768.0 * std::pow(10.0, dbfs / 20.0));
    std::vector<float> f(320);
    for (auto& v : f) v = static_cast<float>(g(rng));
    return f;
  };
  for (int i = 0; i < 100; ++i) {
    auto f = frame_at(-65);
    CHECK_FALSE(vad.is_speech(f.data(), f.size()));
  }
  CHECK(vad.noise_floor_dbfs() == Approx(-65).margin(2));
  auto loud = frame_at(-30);
  CHECK(vad.is_speech(loud.data(), loud.size()));
  // A louder fan comes on: speech at first, then (2 dB/s) the floor catches up, the noise is quiet.
  int speech_frames = 0;
  for (int i = 0; i < 800; ++i) {
    auto f = frame_at(-45);
    speech_frames += vad.is_speech(f.data(), f.size());
  }
  CHECK(vad.noise_floor_dbfs() == Approx(-45).margin(3));
  CHECK(speech_frames < 800);
  auto after = frame_at(-45);
  CHECK_FALSE(vad.is_speech(after.data(), after.size()));
  auto voice = frame_at(-25);
  CHECK(vad.is_speech(voice.data(), voice.size()));
}

TEST_CASE("digital silence does not make the VAD hear every whisper", "[vad]") {
  EnergyVad vad(EnergyVadConfig{}, 16000);
  std::vector<float> zero(320, 0.0f), faint(320, 20.0f);  // -64 dBFS
  for (int i = 0; i < 50; ++i) (void)vad.is_speech(zero.data(), zero.size());
  CHECK(vad.noise_floor_dbfs() == Approx(-90));
  CHECK_FALSE(vad.is_speech(faint.data(), faint.size()));  // below min_speech_dbfs
}

TEST_CASE("WebRTC VAD, when built in, tells speech-band noise from silence", "[vad]") {
  if (!webrtc_vad_available()) {
    CHECK_FALSE(make_webrtc_vad(1).ok());
    WARN("skipped: built without webrtc-audio-processing");
    return;
  }
  auto made = make_webrtc_vad(1);
  REQUIRE(made.ok());
  auto& vad = **made;
  std::vector<float> zero(320, 0.0f);
  int silent = 0;
  for (int i = 0; i < 50; ++i) silent += vad.is_speech(zero.data(), zero.size());
  CHECK(silent == 0);
  if (!nadine::asr::test::have_flite()) return;
  auto speech = nadine::asr::test::flite_speech("How are you today");
  REQUIRE(speech.has_value());
  int voiced = 0, frames = 0;
  std::vector<float> f(320);
  for (std::size_t at = 0; at + 320 <= speech->samples.size(); at += 320, ++frames) {
    for (std::size_t i = 0; i < 320; ++i) f[i] = speech->samples[at + i];
    voiced += vad.is_speech(f.data(), f.size());
  }
  CHECK(voiced > frames / 3);
}

TEST_CASE("word error rate counts edits over reference words, ignoring case and punctuation", "[wer]") {
  CHECK(word_errors("Hello, Nadine.", "hello nadine").edits == 0);
  const auto e = word_errors("what is your name", "what is the name please");
  CHECK(e.edits == 2);  // one substitution, one insertion
  CHECK(e.reference_words == 4);
  CHECK(e.rate() == Approx(0.5));
  CHECK(word_errors("go forward ten meters", "").edits == 4);
  CHECK(normalise_words("I'm here!") == std::vector<std::string>{"i'm", "here"});
}
