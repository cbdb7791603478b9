// Spoken sentences -> WAV source -> pipeline (VAD, endpointer, pocketsphinx) -> utterance text.
#include <catch2/catch.hpp>

#include <filesystem>
#include <iostream>

#include "nadine/asr/word_error_rate.h"
#include "speech_corpus.h"
#include "test_audio.h"

using namespace nadine;
using namespace nadine::asr;
using namespace nadine::asr::test;

namespace {

bool have_models() { return std::filesystem::exists("/usr/share/pocketsphinx/model/en-us/en-us.lm.bin"); }

std::unique_ptr<AsrPipeline> pocketsphinx_pipeline(AsrConfig c = AsrConfig{}) {
  auto made = AsrPipeline::create(c, "ps");
  REQUIRE(made.ok());
  return std::move(made).value();
}

}  // namespace

TEST_CASE("Debian's recorded 'go forward ten meters' is transcribed exactly", "[pocketsphinx]") {
  const std::filesystem::path raw = "/usr/share/pocketsphinx/test/data/goforward.raw";
  if (!have_models() || !std::filesystem::exists(raw)) {
    WARN("skipped: pocketsphinx-en-us or pocketsphinx-testdata is not installed");
    return;
  }
  auto audio = audio::read_raw_file(raw, {16000, 1});
  REQUIRE(audio.ok());
  append_silence(*audio, 1.0);
  auto pipeline = pocketsphinx_pipeline();
  const Run run = play(*pipeline, *audio);
  REQUIRE(run.finals.size() == 1);
  CHECK(run.finals[0].text == "go forward ten meters");
  CHECK(run.finals[0].backend == "pocketsphinx");
  CHECK(run.finals[0].confidence > 0.0);
  CHECK(run.finals[0].confidence <= 1.0);
}

TEST_CASE("flite sentences in one stream become one utterance each, WER bounded", "[pocketsphinx][wer]") {
  if (!have_models() || !have_flite()) {
    WARN("skipped: pocketsphinx-en-us, flite or sox is not installed");
    return;
  }
  const auto& sentences = corpus_sentences();
  audio::PcmAudio stream;
  stream.format = {16000, 1};
  std::mt19937 rng(17);
  std::vector<double> starts;
  append_noise(stream, 0.5, -65, rng);
  for (const auto& s : sentences) {
    auto speech = flite_speech(s);
    REQUIRE(speech.has_value());
    starts.push_back(stream.seconds());
    // A quiet room, not digital silence, between turns: the VAD has to adapt to it.
    for (auto v : speech->samples) stream.samples.push_back(v);
    append_noise(stream, 1.2, -65, rng);
  }
  AsrConfig c;
  auto pipeline = pocketsphinx_pipeline(c);
  const Run run = play(*pipeline, stream);

  REQUIRE(run.finals.size() == sentences.size());
  WordErrors total;
  for (std::size_t i = 0; i < sentences.size(); ++i) {
    const WordErrors e = word_errors(sentences[i], run.finals[i].text);
    total.edits += e.edits;
    total.reference_words += e.reference_words;
    std::cout << "  ref: " << sentences[i] << "\n  hyp: " << run.finals[i].text << "  (conf "
              << run.finals[i].confidence << ")\n";
    CHECK(to_seconds(run.finals[i].start) == Approx(starts[i]).margin(0.4));
  }
  std::cout << "flite slt -> pocketsphinx WER " << 100.0 * total.rate() << " % (" << total.edits << "/"
            << total.reference_words << ")\n";
  // Measured 1 edit in 56 words (1.8 %: "where did you live") on Debian 12, pocketsphinx
  // 5prealpha + flite 2.2 slt; the bound allows 4 edits, room for a model update, not for a
  // broken pipeline (clipped onsets or merged turns cost far more).
  CHECK(total.edits <= 4);
  CHECK(pipeline->stats().missing_chunks == 0);
  CHECK(run.partials.size() > 0);  // pocketsphinx gives partial hypotheses while the user speaks
}

TEST_CASE("other flite voices decode too", "[pocketsphinx][wer]") {
  if (!have_models() || !have_flite()) {
    WARN("skipped: pocketsphinx-en-us, flite or sox is not installed");
    return;
  }
  WordErrors total;
  for (const std::string voice : {"rms", "awb", "kal16"}) {
    for (const std::string sentence : {"What is your name", "Nice to meet you"}) {
      auto speech = flite_speech(sentence, voice);
      REQUIRE(speech.has_value());
      audio::PcmAudio a;
      a.format = {16000, 1};
      append_silence(a, 0.3);
      append(a, *speech);
      append_silence(a, 1.0);
      auto pipeline = pocketsphinx_pipeline();
      const Run run = play(*pipeline, a);
      REQUIRE(run.finals.size() == 1);
      const WordErrors e = word_errors(sentence, run.finals[0].text);
      total.edits += e.edits;
      total.reference_words += e.reference_words;
      std::cout << "  " << voice << ": " << run.finals[0].text << "\n";
    }
  }
  std::cout << "flite rms/awb/kal16 -> pocketsphinx WER " << 100.0 * total.rate() << " %\n";
  // Measured 0 edits in 24 words.
  CHECK(total.edits <= 2);
}

TEST_CASE("a missing pocketsphinx model is a clear error at creation", "[pocketsphinx]") {
  AsrConfig c;
  c.pocketsphinx.model_dir = "/nonexistent/model";
  auto made = AsrPipeline::create(c, "x");
  REQUIRE_FALSE(made.ok());
  CHECK(made.error().code == ErrorCode::kNotFound);
  CHECK(made.error().message.find("/nonexistent/model") != std::string::npos);
}
