#include "nadine/asr/end_of_turn.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <vector>

namespace nadine::asr {

namespace {

std::vector<std::string> words_of(std::string_view text) {
  std::vector<std::string> words;
  std::string word;
  for (char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    if (std::isalnum(c) || c == '\'') {
      word += static_cast<char>(std::tolower(c));
    } else if (!word.empty()) {
      words.push_back(std::move(word));
      word.clear();
    }
  }
  if (!word.empty()) words.push_back(std::move(word));
  return words;
}

bool one_of(const std::string& word, std::initializer_list<std::string_view> list) {
  return std::find(list.begin(), list.end(), word) != list.end();
}

// Words a finished sentence does not end on: conjunctions, fillers, articles, prepositions,
// possessives, auxiliaries and subject pronouns ("I think that", "we went to the", "and um").
bool leaves_turn_open(const std::string& w) {
  return one_of(w, {"and", "so", "because", "but", "or", "nor", "cause", "cos", "then", "if", "when", "while",
                    "although", "though", "unless", "since", "that", "which", "who", "whose", "where",
                    "um", "uh", "er", "erm", "hmm", "ah", "eh", "like", "well", "actually", "basically",
                    "the", "a", "an", "my", "your", "his", "her", "our", "their", "its", "this", "these",
                    "those", "some", "any", "every", "no",
                    "to", "of", "in", "on", "at", "for", "with", "from", "by", "about", "into", "onto",
                    "than", "as", "over", "under", "after", "before", "between", "through",
                    "is", "are", "was", "were", "am", "be", "been", "have", "has", "had", "do", "does",
                    "did", "will", "would", "can", "could", "should", "shall", "must", "might", "may",
                    "i", "we", "they", "he", "she", "you", "very", "really", "more", "most", "also", "just",
                    "not", "going", "want", "wanted", "think", "mean", "guess"});
}

// A clause that depends on a main one still to come: "if it rains", "when I was young",
// "before I forget".
bool opens_subordinate_clause(const std::string& w) {
  return one_of(w, {"if", "when", "whenever", "while", "although", "though", "unless", "until", "because", "since",
                    "before", "after", "once", "as", "whether"});
}

// Openers of a phrase that is rarely a whole turn on its own: "in the morning", "last summer",
// "to be honest", "my sister".
bool opens_phrase(const std::string& w) {
  return one_of(w, {"in", "on", "at", "after", "before", "during", "for", "with", "from", "to", "by", "about",
                    "last", "next", "every", "my", "your", "his", "her", "our", "their", "the", "a", "an", "this",
                    "that", "these", "those", "some", "when", "if"});
}

bool is_auxiliary(const std::string& w) {
  return one_of(w, {"is", "are", "was", "were", "do", "does", "did", "can", "could", "will", "would", "should",
                    "shall", "have", "has", "had", "may", "might", "am", "'s", "must"});
}

bool opens_question(const std::string& w) {
  // Yes/no questions open with the auxiliary; wh-questions are told apart above.
  return one_of(w, {"is", "are", "was", "were", "do", "does", "did", "can", "could", "will", "would", "should",
                    "shall", "have", "has", "may", "might", "am", "tell"});
}

}  // namespace

const char* to_string(TextCue cue) {
  switch (cue) {
    case TextCue::kComplete: return "complete";
    case TextCue::kQuestion: return "question";
    case TextCue::kIncomplete: return "incomplete";
    case TextCue::kUnknown: break;
  }
  return "unknown";
}

TextCue classify_transcript(std::string_view text) {
  const auto last = text.find_last_not_of(" \t\r\n");
  if (last == std::string_view::npos) return TextCue::kUnknown;
  const std::vector<std::string> words = words_of(text);
  if (words.empty()) return TextCue::kUnknown;
  // Punctuation from a recogniser that writes it decides at once (a trailing comma or dash is a
  // phrase boundary inside the turn).
  const char end = text[last];
  if (end == ',' || end == '-' || end == ';' || end == ':') return TextCue::kIncomplete;
  if (leaves_turn_open(words.back()) && !(words.size() == 1 && one_of(words.back(), {"no", "well"})))
    return TextCue::kIncomplete;
  if (end == '?') return TextCue::kQuestion;
  const std::string& first = words.front();
  // "when is breakfast" asks; "when I was young" waits for its main clause.
  const bool wh_question = words.size() >= 2 && one_of(first, {"when", "where", "how", "what", "who", "why", "which"}) &&
                           (is_auxiliary(words[1]) || one_of(words[1], {"about", "much", "many", "long", "old", "far", "often"}));
  if (wh_question || (words.size() == 1 && one_of(first, {"why", "how", "what", "where", "when", "who"})))
    return TextCue::kQuestion;
  if (end != '.' && end != '!') {
    if (opens_subordinate_clause(first) && words.size() <= 5) return TextCue::kIncomplete;
    if (opens_phrase(first) && words.size() <= 3) return TextCue::kIncomplete;
  }
  if (opens_question(first)) return TextCue::kQuestion;
  return TextCue::kComplete;
}

int count_syllables(std::string_view text) {
  int syllables = 0;
  for (const std::string& w : words_of(text)) {
    int groups = 0;
    bool in_vowel = false;
    for (char c : w) {
      const bool vowel = c == 'a' || c == 'e' || c == 'i' || c == 'o' || c == 'u' || c == 'y';
      if (vowel && !in_vowel) ++groups;
      in_vowel = vowel;
    }
    if (groups > 1 && w.size() > 2 && w.back() == 'e' && w[w.size() - 2] != 'l') --groups;  // silent e
    syllables += std::max(groups, 1);
  }
  return syllables;
}

EndOfTurnDecision decide_end_of_turn(const EndOfTurnConfig& c, std::uint32_t fixed_silence_ms, const TurnCues& cues) {
  EndOfTurnDecision d;
  d.text = classify_transcript(cues.text);
  d.pitch = cues.pitch.trend;
  if (c.mode == "fixed") {
    d.silence_ms = fixed_silence_ms;
    d.reason = "fixed";
    return d;
  }
  std::uint32_t base = c.neutral_silence_ms;
  switch (d.text) {
    case TextCue::kIncomplete:
      // An unfinished sentence wins over any pitch: "and" with a falling pitch is still "and".
      base = c.incomplete_silence_ms;
      d.reason = "unfinished text";
      break;
    case TextCue::kQuestion:
      // Questions end rising (yes/no) or falling (wh-): only a level pitch leaves doubt.
      base = d.pitch == PitchTrend::kLevel ? c.neutral_silence_ms : c.complete_silence_ms;
      d.reason = d.pitch == PitchTrend::kLevel ? "question, level pitch" : "question";
      break;
    case TextCue::kComplete:
      base = d.pitch == PitchTrend::kFalling || d.pitch == PitchTrend::kUnknown ? c.complete_silence_ms
                                                                                 : c.neutral_silence_ms;
      d.reason = d.pitch == PitchTrend::kFalling   ? "complete, falling pitch"
                 : d.pitch == PitchTrend::kUnknown ? "complete, no pitch"
                                                   : "complete, pitch not falling";
      break;
    case TextCue::kUnknown:
      base = d.pitch == PitchTrend::kFalling ? c.complete_silence_ms : c.neutral_silence_ms;
      d.reason = d.pitch == PitchTrend::kFalling ? "no text, falling pitch" : "no text";
      break;
  }
  if (cues.syllables_per_s > 0)
    d.rate_factor = std::clamp(c.reference_syllables_per_s / cues.syllables_per_s, c.min_rate_factor, c.max_rate_factor);
  const double scaled = static_cast<double>(base) * d.rate_factor;
  d.silence_ms = static_cast<std::uint32_t>(
      std::clamp(scaled, static_cast<double>(c.decide_after_ms), static_cast<double>(c.max_silence_ms)));
  return d;
}

double SpeakingRate::of(std::string_view text, double speech_s) {
  // Under a second of speech, or fewer than three syllables, says little about a person's rate.
  const int syllables = count_syllables(text);
  if (speech_s < 1.0 || syllables < 3) return 0;
  return syllables / speech_s;
}

double SpeakingRate::current(std::string_view text, double speech_s) const {
  const double now = of(text, speech_s);
  if (now <= 0) return mean_;
  if (mean_ <= 0) return now;
  return smoothing_ * now + (1 - smoothing_) * mean_;
}

void SpeakingRate::end_turn(std::string_view text, double speech_s) {
  const double now = of(text, speech_s);
  if (now <= 0) return;
  mean_ = mean_ <= 0 ? now : smoothing_ * now + (1 - smoothing_) * mean_;
}

}  // namespace nadine::asr
