#pragma once
// Incremental parsers for streamed bodies: Server-Sent Events (OpenAI-compatible servers) and
// newline-delimited JSON (Ollama's native /api/chat). Bytes arrive in arbitrary pieces, lines and
// events may be split anywhere, so both buffer until a boundary.
#include <functional>
#include <string>
#include <string_view>

namespace nadine::llm {

class SseParser {
 public:
  // Called with the joined `data:` payload of each complete event.
  using EventHandler = std::function<void(const std::string& data)>;
  explicit SseParser(EventHandler on_event) : on_event_(std::move(on_event)) {}

  void feed(std::string_view bytes);
  // End of body: an event without its closing blank line is discarded (WHATWG EventSource).
  void finish();
  std::size_t events() const { return events_; }

 private:
  void take_line(std::string_view line);
  void dispatch();

  EventHandler on_event_;
  std::string pending_;  // bytes of an incomplete line
  std::string data_;     // data lines of the current event
  bool has_data_ = false;
  bool skip_lf_ = false;  // a '\r' ended the last line; a following '\n' belongs to it
  std::size_t events_ = 0;
};

class NdjsonParser {
 public:
  using LineHandler = std::function<void(const std::string& line)>;
  explicit NdjsonParser(LineHandler on_line) : on_line_(std::move(on_line)) {}

  void feed(std::string_view bytes);
  void finish();

 private:
  void emit(std::string line);

  LineHandler on_line_;
  std::string pending_;
};

}  // namespace nadine::llm
