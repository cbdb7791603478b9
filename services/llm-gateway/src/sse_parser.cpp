#include "nadine/llm/sse_parser.h"

namespace nadine::llm {

void SseParser::feed(std::string_view bytes) {
  for (char c : bytes) {
    if (skip_lf_) {
      skip_lf_ = false;
      if (c == '\n') continue;
    }
    if (c == '\r' || c == '\n') {
      skip_lf_ = (c == '\r');
      take_line(pending_);
      pending_.clear();
    } else {
      pending_.push_back(c);
    }
  }
}

void SseParser::finish() {
  // WHATWG EventSource: at end of file an event without its closing blank line is discarded, so
  // a body cut mid-event reads as a cut stream, not as a malformed chunk.
  pending_.clear();
  data_.clear();
  has_data_ = false;
}

void SseParser::take_line(std::string_view line) {
  if (line.empty()) {  // blank line: the event is complete
    dispatch();
    return;
  }
  if (line.front() == ':') return;  // comment, e.g. ": ping"
  const auto colon = line.find(':');
  const std::string_view field = line.substr(0, colon);
  std::string_view value;
  if (colon != std::string_view::npos) {
    value = line.substr(colon + 1);
    if (!value.empty() && value.front() == ' ') value.remove_prefix(1);
  }
  if (field != "data") return;  // event:, id:, retry: carry nothing we use
  if (has_data_) data_.push_back('\n');
  data_.append(value);
  has_data_ = true;
}

void SseParser::dispatch() {
  if (!has_data_) return;
  std::string data;
  data.swap(data_);
  has_data_ = false;
  ++events_;
  on_event_(data);
}

void NdjsonParser::feed(std::string_view bytes) {
  for (char c : bytes) {
    if (c == '\n') {
      emit(std::move(pending_));
      pending_.clear();
    } else {
      pending_.push_back(c);
    }
  }
}

void NdjsonParser::finish() {
  emit(std::move(pending_));
  pending_.clear();
}

void NdjsonParser::emit(std::string line) {
  while (!line.empty() && (line.back() == '\r' || line.back() == ' ' || line.back() == '\t')) line.pop_back();
  std::size_t start = 0;
  while (start < line.size() && (line[start] == ' ' || line[start] == '\t')) ++start;
  if (start == line.size()) return;
  on_line_(line.substr(start));
}

}  // namespace nadine::llm
