#include "nadine/llm/sse_parser.h"

#include <catch2/catch.hpp>

#include "fixture_files.h"

using namespace nadine::llm;
using nadine::llm::testing::fixture;
using nadine::llm::testing::random_pieces;

namespace {

std::vector<std::string> events_of(const std::vector<std::string>& pieces) {
  std::vector<std::string> events;
  SseParser parser([&](const std::string& data) { events.push_back(data); });
  for (const auto& p : pieces) parser.feed(p);
  parser.finish();
  return events;
}

const std::vector<std::string> kSseFixtures = {
    "openai_chat_stream_text_gpt41nano.sse", "openai_chat_stream_tool_call_gpt35.sse",
    "compat_deepseek_stream_tool_call.sse", "compat_xai_stream_tool_call.sse",
    "compat_qwen_stream_tool_call.sse",     "compat_groq_stream_tool_call.sse",
    "openai_transcription_stream_docs.sse"};

}  // namespace

TEST_CASE("every SSE fixture gives the same events whole and in random pieces") {
  for (const auto& name : kSseFixtures) {
    const std::string body = fixture(name);
    const auto whole = events_of({body});
    REQUIRE(whole.size() > 2);
    for (unsigned seed = 1; seed <= 5; ++seed) {
      INFO(name << " seed " << seed);
      CHECK(events_of(random_pieces(body, seed)) == whole);
    }
  }
}

TEST_CASE("SSE events of the chunk fixtures match their jsonl recordings") {
  for (const std::string stem : {"openai_chat_stream_text_gpt41nano", "compat_deepseek_stream_tool_call",
                                 "compat_xai_stream_tool_call", "compat_qwen_stream_tool_call",
                                 "compat_groq_stream_tool_call"}) {
    INFO(stem);
    auto events = events_of({fixture(stem + ".sse")});
    REQUIRE(events.back() == "[DONE]");
    events.pop_back();
    std::vector<std::string> lines;
    std::stringstream jsonl(fixture(stem + ".chunks.jsonl"));
    for (std::string line; std::getline(jsonl, line);) {
      if (!line.empty()) lines.push_back(line);
    }
    CHECK(events == lines);
  }
}

TEST_CASE("SSE accepts CRLF, data without a space, comments, event and id lines, multi-line data") {
  const std::string body =
      ": ping\r\n\r\nevent: message\r\nid: 7\r\ndata:{\"a\":1}\r\n\r\ndata: line one\ndata: line two\n\nretry: 10\n\n"
      "data: last";
  const auto events = events_of(random_pieces(body, 3, 3));
  REQUIRE(events.size() == 2);  // "data: last" has no closing blank line: discarded at the end
  CHECK(events[0] == "{\"a\":1}");
  CHECK(events[1] == "line one\nline two");
}

TEST_CASE("SSE splits a CR from its LF across pieces without inventing an empty event") {
  std::vector<std::string> events;
  SseParser parser([&](const std::string& d) { events.push_back(d); });
  parser.feed("data: x\r");
  parser.feed("\n");
  CHECK(events.empty());
  parser.feed("\r\n");
  CHECK(events == std::vector<std::string>{"x"});
}

TEST_CASE("NDJSON lines survive random splits and blank lines") {
  const std::string body = fixture("ollama_api_chat_stream_tools.ndjson") + "\n\n";
  std::vector<std::string> whole, split;
  NdjsonParser a([&](const std::string& l) { whole.push_back(l); });
  a.feed(body);
  a.finish();
  NdjsonParser b([&](const std::string& l) { split.push_back(l); });
  for (const auto& p : random_pieces(body, 11, 5)) b.feed(p);
  b.finish();
  CHECK(whole.size() == 2);
  CHECK(split == whole);
}
