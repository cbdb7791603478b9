#include "nadine/memory/episode_windows.h"

#include <ctime>

namespace nadine::memory {

std::optional<WindowRange> EpisodeWindower::on_message(WindowState& state) const {
  ++state.message_count;
  if (state.message_count - state.next_window_start < size_) return std::nullopt;
  WindowRange range{state.next_window_start, state.message_count};
  state.covered_until = state.message_count;
  state.next_window_start += stride_;
  return range;
}

std::optional<WindowRange> EpisodeWindower::on_session_end(WindowState& state) const {
  if (state.message_count <= state.covered_until) return std::nullopt;
  // The tail starts where the open window starts, so it keeps the one-interaction overlap.
  WindowRange range{state.next_window_start, state.message_count};
  state.covered_until = state.message_count;
  return range;
}

std::string format_iso_utc(std::int64_t unix_ns) {
  const std::time_t seconds = static_cast<std::time_t>(unix_ns / 1'000'000'000LL);
  std::tm tm{};
  gmtime_r(&seconds, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

std::string format_readable_date(std::int64_t unix_ns) {
  const std::time_t seconds = static_cast<std::time_t>(unix_ns / 1'000'000'000LL);
  std::tm tm{};
  gmtime_r(&seconds, &tm);
  char buf[48];
  std::strftime(buf, sizeof buf, "%A %-d %B %Y", &tm);
  return buf;
}

std::string format_segment_text(std::int64_t session_start_unix_ns, const std::vector<SegmentLine>& lines) {
  // ISO for machines, words for people and for questions that name a month or a weekday.
  std::string text = "[" + format_iso_utc(session_start_unix_ns) + " " + format_readable_date(session_start_unix_ns) + "]";
  for (const auto& line : lines) {
    text += '\n';
    text += line.speaker;
    text += ": ";
    // One line per message, so that a message's own line breaks cannot look like new speakers.
    for (char c : line.text) text += (c == '\n' || c == '\r') ? ' ' : c;
  }
  return text;
}

std::string segment_embedding_text(std::string_view segment_text) {
  std::string out;
  std::size_t start = 0;
  bool first = true;
  while (start <= segment_text.size()) {
    std::size_t end = segment_text.find('\n', start);
    if (end == std::string_view::npos) end = segment_text.size();
    std::string_view line = segment_text.substr(start, end - start);
    start = end + 1;
    if (first && line.size() >= 2 && line.front() == '[' && line.back() == ']') {
      first = false;
      continue;
    }
    first = false;
    const std::size_t colon = line.find(": ");
    if (colon != std::string_view::npos) line.remove_prefix(colon + 2);
    if (!out.empty()) out += '\n';
    out += line;
    if (end == segment_text.size()) break;
  }
  return out;
}

}  // namespace nadine::memory
