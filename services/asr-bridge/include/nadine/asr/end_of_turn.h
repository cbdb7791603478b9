#pragma once
// How much silence ends a turn. People leave ~200 ms between turns, so a fixed 600 ms wait is
// slow after a finished sentence and still too short after "I was going to say, um ...". The
// decision here reads three cues at the start of a pause and returns the silence that ends it:
//   - the partial transcript: a complete sentence or question, versus a trailing conjunction,
//     filler, article or preposition ("and", "so", "because", "um", "the", "to", ...);
//   - prosody: the pitch over the last voiced stretch falling (a statement's end) versus level or
//     rising (continuation; rising after a question is an ending);
//   - the speaker's rate: a slow speaker pauses longer inside a turn, so the silence is scaled
//     by reference rate / their rate (bounded).
// Pure logic: no audio, no clock. `mode: fixed` returns `end_silence_ms` whatever the cues.
#include <cstdint>
#include <string>
#include <string_view>

#include "nadine/asr/pitch_tracker.h"

namespace nadine::asr {

struct EndOfTurnConfig {
  std::string mode = "fixed";               // fixed | adaptive
  bool speculative = false;                 // a tentative final at decide_after_ms, confirmed or cancelled later
  std::uint32_t decide_after_ms = 160;      // the cues are read after this much silence (and a tentative final may go out)
  std::uint32_t complete_silence_ms = 200;  // complete text and prosody agreeing (falling; rising after a question)
  std::uint32_t neutral_silence_ms = 500;   // complete text but level prosody, or no text/pitch to go by
  std::uint32_t incomplete_silence_ms = 1100;  // a trailing conjunction/filler/function word
  std::uint32_t max_silence_ms = 2000;      // never wait longer than this
  double reference_syllables_per_s = 4.0;   // a typical rate; slower speakers get more silence
  double min_rate_factor = 0.8;
  double max_rate_factor = 1.5;
  double rate_smoothing = 0.3;              // weight of the newest turn in the speaker's mean rate
  PitchConfig pitch;
};

enum class TextCue { kUnknown, kComplete, kQuestion, kIncomplete };
const char* to_string(TextCue cue);

// Classifies a partial transcript (recogniser output: lower case, maybe without punctuation).
TextCue classify_transcript(std::string_view text);
// Vowel groups in the words, a rough syllable count (for the speaking rate).
int count_syllables(std::string_view text);

struct TurnCues {
  std::string text;          // the partial transcript so far
  PitchSummary pitch;        // over the last voiced stretch before the pause
  double syllables_per_s = 0;  // this speaker's rate (0 = unknown)
};

struct EndOfTurnDecision {
  std::uint32_t silence_ms = 0;  // the silence (from the end of speech) that ends the turn
  TextCue text = TextCue::kUnknown;
  PitchTrend pitch = PitchTrend::kUnknown;
  double rate_factor = 1;
  const char* reason = "";       // for logs and the benchmark
};

EndOfTurnDecision decide_end_of_turn(const EndOfTurnConfig& config, std::uint32_t fixed_silence_ms,
                                     const TurnCues& cues);

// The speaker's rate across turns: the current turn's syllables per second once it holds enough
// speech, blended into a running mean kept between turns.
class SpeakingRate {
 public:
  explicit SpeakingRate(double smoothing) : smoothing_(smoothing) {}
  // The rate to use now, given the current turn's text and speech duration (seconds).
  double current(std::string_view text, double speech_s) const;
  // The turn ended: fold its rate into the mean.
  void end_turn(std::string_view text, double speech_s);
  double mean() const { return mean_; }

 private:
  static double of(std::string_view text, double speech_s);
  double smoothing_;
  double mean_ = 0;
};

}  // namespace nadine::asr
