#pragma once
// The OpenAI chat-completions wire format (and Ollama's native /api/chat): request bodies, the
// streamed-chunk accumulator, whole responses, error envelopes and embeddings. Pure functions over
// text, so every recorded fixture can be fed through them without a network.
#include <map>
#include <string>
#include <vector>

#include "nadine/common/result.h"
#include "nadine/llm/chat_types.h"

namespace nadine::llm {

// What the server accepts; defaults suit OpenAI itself (agent-llm.md §4, §7).
struct WireOptions {
  std::string model;
  bool stream = true;
  bool include_usage = true;                      // stream_options.include_usage
  std::string max_tokens_param = "max_tokens";    // or "max_completion_tokens"
  int default_max_tokens = 0;                     // used when the request sets none; 0 = omit
  bool send_tool_choice = true;                   // Ollama ignores tool_choice: leave it out
  bool send_parallel_tool_calls = true;           // send "parallel_tool_calls" when tools are present
  bool parallel_tool_calls = false;
  bool single_system_message = false;             // join all system messages into the first one
  bool schema_with_tools = true;                  // send response_format even when tools are present
};

// POST /v1/chat/completions body. Fails (kInvalidArgument) on a tool or response schema that is
// not JSON, an invalid tool name, or a tool message without its call id.
Result<std::string> build_chat_body(const ChatRequest& request, const WireOptions& options);
// POST /api/chat body (Ollama native): arguments as objects, `format`, `options`.
Result<std::string> build_ollama_chat_body(const ChatRequest& request, const WireOptions& options);

// Assembles one streamed chat-completions response from its SSE data payloads (agent-llm.md §5).
class ChatStreamAccumulator {
 public:
  // Applies one `data:` payload. Returns the text to forward (empty if none). An `error` object in
  // the chunk, or a payload that is not JSON, is an error that ends the stream.
  Result<std::string> add_event(const std::string& data);
  bool saw_done() const { return saw_done_; }
  bool saw_finish_reason() const { return !finish_reason_.empty(); }
  bool has_tool_calls() const { return !calls_.empty(); }
  // At end of body: the assembled answer, or kUnavailable for a truncated stream (neither
  // [DONE] nor a finish_reason arrived).
  Result<ChatResult> finish() const;
  const std::string& model() const { return model_; }

 private:
  struct PartialCall {
    int index = 0;
    std::string id, name, arguments;
  };
  std::vector<PartialCall> calls_;  // kept sorted by index
  std::string text_, reasoning_, finish_reason_, model_;
  Usage usage_;
  bool saw_done_ = false;
};

// Same for Ollama's native NDJSON stream (one JSON object per line, the last with "done": true).
class OllamaStreamAccumulator {
 public:
  Result<std::string> add_line(const std::string& line);
  bool done() const { return done_; }
  Result<ChatResult> finish() const;

 private:
  std::vector<ToolCall> calls_;
  std::string text_, reasoning_, finish_reason_, model_;
  Usage usage_;
  bool done_ = false;
};

// A whole (non-streamed) response: chat.completion, or Ollama's /api/chat object.
Result<ChatResult> parse_chat_completion(const std::string& body);
Result<ChatResult> parse_ollama_chat_response(const std::string& body);

// An error answer, from the envelope {"error":{message,type,param,code}}, Ollama's
// {"error":"..."}, or a plain-text body.
struct ApiError {
  int http_status = 0;
  std::string message;
  std::string type;
  std::string code;
  std::string param;
  std::string describe() const;
};
ApiError parse_api_error(int http_status, const std::string& body);

// Embeddings.
std::string build_embeddings_body(const EmbedRequest& request, const std::string& model);
Result<EmbedResult> parse_embeddings_response(const std::string& body);

// Call ids are optional in some servers' answers; missing ones become "call_<n>".
std::string fallback_call_id(std::size_t index);
// True for names OpenAI accepts: [a-zA-Z0-9_-]{1,64}.
bool valid_tool_name(const std::string& name);

}  // namespace nadine::llm
