#pragma once
// The final answer (agent-llm.md §3): tolerant parsing, streaming extraction of the `response`
// text, sentence splitting for early speech, the text-ReAct format, and checks before speech.
#include <string>
#include <string_view>
#include <vector>

#include "nadine/common/result.h"

namespace nadine::agent {

struct FinalAnswer {
  std::string response;
  std::string emotion = "neutral";
  double intensity = 0;
  std::string cause = "none";
  std::string category = "other";
  std::string gesture = "none";
  std::vector<std::string> corrections;  // what was clamped or neutralised, for logs
};

// Finds the JSON object in `text` (code fences and chatter around it are tolerated), validates it
// and normalises: intensity clamped to [0, 1], unknown labels → neutral / other / none.
Result<FinalAnswer> parse_final_answer(std::string_view text, const std::vector<std::string>& gestures);

// Pulls the value of "response" out of a JSON answer while it streams in.
class ResponseStreamExtractor {
 public:
  // Returns the newly decoded characters of the response string (may be empty).
  std::string feed(std::string_view chunk);
  bool started() const { return state_ >= State::kInString; }
  bool finished() const { return state_ == State::kDone; }

 private:
  enum class State { kSeekKey, kSeekColon, kSeekQuote, kInString, kDone };
  std::string buffer_;
  std::size_t pos_ = 0;
  State state_ = State::kSeekKey;
  bool escape_ = false;
  std::string unicode_;  // pending \uXXXX digits
  bool in_unicode_ = false;
};

// Emits whole sentences as text arrives, so speech starts with the first one.
class SentenceChunker {
 public:
  std::vector<std::string> push(std::string_view text);
  std::string flush();  // the rest, trimmed (may be empty)

 private:
  std::string pending_;
};

struct ReactStep {
  enum class Kind { kAction, kFinal, kInvalid };
  Kind kind = Kind::kInvalid;
  std::string action;
  std::string action_input;
  std::string final_text;
  std::string error;  // the observation to feed back for kInvalid
};
ReactStep parse_react(std::string_view text);

// Output checks before speech (agent-llm.md §9.5): URLs, role tokens, boundary markers and long
// digit strings are removed. Returns the cleaned text.
std::string sanitize_for_speech(const std::string& text);

}  // namespace nadine::agent
