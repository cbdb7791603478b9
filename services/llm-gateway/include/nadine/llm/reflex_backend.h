#pragma once
// The offline brain: deterministic rules, not a language model, and it says so whenever it talks
// about itself. It handles greetings, farewells, thanks, compliments, insults, names and facts a
// person tells, questions about what it remembers (from the LONG-TERM MEMORIES block of the
// prompt), and weather/news/Wikipedia/web requests by calling the offered tool and then phrasing
// the tool's result. Anything else gets an honest "my language model is not connected".
#include <string>
#include <vector>

#include "nadine/llm/chat_backend.h"

namespace nadine::llm {

struct ReflexConfig {
  std::string robot_name = "Nadine";  // used when it introduces itself
  int embedding_dimension = 256;      // hashed embeddings
  int stream_piece_chars = 16;        // size of the streamed pieces of a reply
};

// What the reflex brain reads from a prompt laid out as in agent-llm.md §2.
struct PromptView {
  std::string utterance;                  // the last user message
  std::string user_name;                  // USER DATA "name:" ("" when unknown)
  std::string user_id;                    // USER DATA "user_id:"
  bool returning_user = false;
  std::vector<std::string> memories;      // LONG-TERM MEMORIES entries, "[n] (date)" stripped
  bool wants_json = false;                // a response schema or an ANSWER FORMAT block
  std::vector<std::string> gestures;      // the gesture enum of the response schema, if any
};
PromptView read_prompt(const ChatRequest& request);

// The structured final answer (agent-llm.md §3).
struct ReflexAnswer {
  std::string response;
  std::string emotion = "neutral";
  double intensity = 0.0;
  std::string cause = "none";
  std::string category = "other";
  std::string gesture = "none";
  std::string to_json() const;
};

// The decision for one turn: either a tool call or an answer.
struct ReflexDecision {
  bool is_tool_call = false;
  ToolCall call;
  ReflexAnswer answer;
};
ReflexDecision decide(const ChatRequest& request, const ReflexConfig& config);

// Deterministic hashed bag-of-features embedding (words, word pairs, character trigrams), L2-normalised.
std::vector<float> hashed_embedding(const std::string& text, int dimension);

class ReflexBackend final : public ChatBackend {
 public:
  explicit ReflexBackend(ReflexConfig config = {});

  Result<ChatResult> chat(const ChatRequest& request, const ChunkCallback& on_chunk,
                          const CancelToken& cancel) override;
  Result<EmbedResult> embed(const EmbedRequest& request) override;
  std::string name() const override { return "reflex"; }
  std::string default_model() const override { return kModelName; }
  BackendStatsSnapshot stats() const override { return stats_.snapshot(); }

  static constexpr const char* kModelName = "reflex-rules (not an LLM)";

 private:
  ReflexConfig config_;
  BackendStats stats_;
};

}  // namespace nadine::llm
