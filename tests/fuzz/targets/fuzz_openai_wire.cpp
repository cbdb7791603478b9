// libFuzzer entry: the OpenAI chat-completions wire format and Ollama's /api/chat (services/
// llm-gateway), fed what a server may answer. Every input goes through all readers: as a whole body
// (completion, Ollama response, error envelope, embeddings) and as a stream (SSE events into the
// chunk accumulator, NDJSON lines into Ollama's). Properties: no exception leaves a reader (each
// returns an error instead), and every string it hands on is valid UTF-8, because it goes into a
// protobuf string field, a log line and a prompt.
#include <cmath>
#include <string>

#include "fuzz_support.h"
#include "nadine/llm/openai_wire.h"
#include "nadine/llm/sse_parser.h"
#include "nadine/text/utf8.h"

namespace {

using nadine::fuzz::violated;
using nadine::text::is_valid_utf8;

void check_text(const std::string& s, const char* what) {
  if (!is_valid_utf8(s)) violated(what);
}

void check_result(const nadine::llm::ChatResult& r) {
  check_text(r.text, "answer text is not UTF-8");
  check_text(r.reasoning, "reasoning is not UTF-8");
  check_text(r.finish_reason, "finish_reason is not UTF-8");
  check_text(r.model, "model is not UTF-8");
  for (const auto& call : r.tool_calls) {
    check_text(call.id, "tool call id is not UTF-8");
    check_text(call.name, "tool call name is not UTF-8");
    check_text(call.arguments_json, "tool call arguments are not UTF-8");
  }
}

template <class T>
void check_error(const nadine::Result<T>& r) {
  if (!r.ok()) check_text(r.error().message, "error message is not UTF-8");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto [sizes, stream] = nadine::fuzz::split_input(data, size);
  const std::string body(stream);

  if (auto r = nadine::llm::parse_chat_completion(body); r.ok()) check_result(*r); else check_error(r);
  if (auto r = nadine::llm::parse_ollama_chat_response(body); r.ok()) check_result(*r); else check_error(r);
  if (auto r = nadine::llm::parse_embeddings_response(body); r.ok()) {
    check_text(r->model, "embedding model is not UTF-8");
    for (const auto& v : r->embeddings) {
      if (r->dimension > 0 && v.size() != static_cast<std::size_t>(r->dimension)) violated("embedding dimension");
      for (float f : v) if (!std::isfinite(f)) violated("embedding value not finite");
    }
  } else {
    check_error(r);
  }
  for (int status : {400, 429, 500}) {
    const auto api = nadine::llm::parse_api_error(status, body);
    check_text(api.describe(), "API error description is not UTF-8");
  }

  nadine::llm::ChatStreamAccumulator chat;
  bool chat_failed = false;
  nadine::llm::SseParser sse([&](const std::string& event) {
    if (chat_failed) return;
    auto text = chat.add_event(event);
    if (text.ok()) check_text(*text, "streamed delta is not UTF-8");
    else { check_error(text); chat_failed = true; }
  });
  for (auto piece : nadine::fuzz::pieces(stream, sizes)) sse.feed(piece);
  sse.finish();
  if (!chat_failed) {
    if (auto r = chat.finish(); r.ok()) check_result(*r); else check_error(r);
  }

  nadine::llm::OllamaStreamAccumulator ollama;
  bool ollama_failed = false;
  nadine::llm::NdjsonParser ndjson([&](const std::string& line) {
    if (ollama_failed) return;
    auto text = ollama.add_line(line);
    if (text.ok()) check_text(*text, "Ollama delta is not UTF-8");
    else { check_error(text); ollama_failed = true; }
  });
  for (auto piece : nadine::fuzz::pieces(stream, sizes)) ndjson.feed(piece);
  ndjson.finish();
  if (!ollama_failed) {
    if (auto r = ollama.finish(); r.ok()) check_result(*r); else check_error(r);
  }
  return 0;
}
