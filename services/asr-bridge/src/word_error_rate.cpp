#include "nadine/asr/word_error_rate.h"

#include <algorithm>
#include <cctype>

namespace nadine::asr {

std::vector<std::string> normalise_words(const std::string& text) {
  std::vector<std::string> words;
  std::string word;
  for (char raw : text) {
    const unsigned char c = static_cast<unsigned char>(raw);
    if (std::isalnum(c) || c == '\'') {
      word.push_back(static_cast<char>(std::tolower(c)));
    } else if (!word.empty()) {
      words.push_back(word);
      word.clear();
    }
  }
  if (!word.empty()) words.push_back(word);
  return words;
}

WordErrors word_errors(const std::string& reference, const std::string& hypothesis) {
  const auto ref = normalise_words(reference);
  const auto hyp = normalise_words(hypothesis);
  std::vector<std::size_t> prev(hyp.size() + 1), cur(hyp.size() + 1);
  for (std::size_t j = 0; j <= hyp.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= ref.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= hyp.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (ref[i - 1] == hyp[j - 1] ? 0 : 1)});
    std::swap(prev, cur);
  }
  return WordErrors{prev[hyp.size()], ref.size()};
}

}  // namespace nadine::asr
