#pragma once
// Word error rate: (substitutions + deletions + insertions) / reference words, after lower-casing
// and dropping punctuation, so "Hello, Nadine." and "hello nadine" match.
#include <string>
#include <vector>

namespace nadine::asr {

std::vector<std::string> normalise_words(const std::string& text);

struct WordErrors {
  std::size_t edits = 0;
  std::size_t reference_words = 0;
  double rate() const { return reference_words == 0 ? 0.0 : static_cast<double>(edits) / reference_words; }
};

WordErrors word_errors(const std::string& reference, const std::string& hypothesis);

}  // namespace nadine::asr
