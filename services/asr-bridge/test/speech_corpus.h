#pragma once
// Sentences a user might say to the robot; spoken by flite at test time (toolchain.md §8).
#include <string>
#include <vector>

namespace nadine::asr::test {

inline const std::vector<std::string>& corpus_sentences() {
  static const std::vector<std::string> kSentences = {
      "Hello, my name is Peter",
      "What is your name",
      "How are you today",
      "Nice to meet you",
      "Where do you live",
      "Can you tell me a joke",
      "What time is it",
      "Turn left and wave at me",
      "I would like some coffee",
      "Do you remember my birthday",
      "The weather is nice today",
      "Please speak more slowly",
  };
  return kSentences;
}

}  // namespace nadine::asr::test
