// libFuzzer entry: the Server-Sent Events and NDJSON stream parsers (services/llm-gateway), fed
// the bytes an OpenAI-compatible or Ollama server sends. Beyond "no crash", the stream cut into
// arbitrary pieces must give exactly the events of a whole-body reading written from the WHATWG
// EventSource rules here (lines end in CRLF, LF or CR; `data` lines join with LF; a blank line
// dispatches; the unterminated tail is dropped).
#include <string>
#include <vector>

#include "fuzz_support.h"
#include "nadine/llm/sse_parser.h"

namespace {

std::vector<std::string> reference_events(std::string_view body) {
  std::vector<std::string> lines;
  std::string line;
  for (std::size_t i = 0; i < body.size(); ++i) {
    const char c = body[i];
    if (c == '\r' || c == '\n') {
      lines.push_back(line);
      line.clear();
      if (c == '\r' && i + 1 < body.size() && body[i + 1] == '\n') ++i;
    } else {
      line.push_back(c);
    }
  }  // `line` now holds the unterminated tail: no line at all
  std::vector<std::string> events;
  std::string data;
  bool has_data = false;
  for (const std::string& l : lines) {
    if (l.empty()) {
      if (has_data) events.push_back(data);
      data.clear();
      has_data = false;
      continue;
    }
    if (l[0] == ':') continue;
    const auto colon = l.find(':');
    std::string field = l.substr(0, colon), value;
    if (colon != std::string::npos) {
      value = l.substr(colon + 1);
      if (!value.empty() && value[0] == ' ') value.erase(0, 1);
    }
    if (field != "data") continue;
    if (has_data) data += '\n';
    data += value;
    has_data = true;
  }
  return events;
}

std::vector<std::string> reference_lines(std::string_view body) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start <= body.size()) {
    std::size_t end = body.find('\n', start);
    if (end == std::string_view::npos) end = body.size();
    std::string_view l = body.substr(start, end - start);
    while (!l.empty() && (l.back() == '\r' || l.back() == ' ' || l.back() == '\t')) l.remove_suffix(1);
    while (!l.empty() && (l.front() == ' ' || l.front() == '\t')) l.remove_prefix(1);
    if (!l.empty()) out.emplace_back(l);
    start = end + 1;
  }
  return out;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto [sizes, stream] = nadine::fuzz::split_input(data, size);

  std::vector<std::string> events;
  nadine::llm::SseParser sse([&](const std::string& e) { events.push_back(e); });
  for (auto piece : nadine::fuzz::pieces(stream, sizes)) sse.feed(piece);
  sse.finish();
  if (events != reference_events(stream)) nadine::fuzz::violated("SSE events differ from the whole-body reading");
  if (sse.events() != events.size()) nadine::fuzz::violated("SSE event count");

  std::vector<std::string> lines;
  nadine::llm::NdjsonParser ndjson([&](const std::string& l) { lines.push_back(l); });
  for (auto piece : nadine::fuzz::pieces(stream, sizes)) ndjson.feed(piece);
  ndjson.finish();
  if (lines != reference_lines(stream)) nadine::fuzz::violated("NDJSON lines differ from the whole-body reading");
  return 0;
}
