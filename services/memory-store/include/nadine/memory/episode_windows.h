#pragma once
// Episodic windows (specs/memory.md section 3): window k of a session covers messages
// [stride*k, stride*k + size), by default size 10 and stride 8 (five interactions, one of overlap).
// Messages are counted, not pairs, so two user turns in a row do not break the arithmetic. A window
// is emitted when its last message arrives; at session end the open tail is flushed as a shorter
// segment unless every message in it is already in a stored window.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace nadine::memory {

struct WindowRange {
  std::int64_t begin = 0;  // first message index in the session
  std::int64_t end = 0;    // one past the last
  bool operator==(const WindowRange&) const = default;
};

// What the store keeps per session (in the sessions table), so windows survive restarts.
struct WindowState {
  std::int64_t message_count = 0;
  std::int64_t next_window_start = 0;
  std::int64_t covered_until = 0;  // messages [0, covered_until) are in some segment
};

class EpisodeWindower {
 public:
  EpisodeWindower(int window_messages = 10, int overlap_messages = 2)
      : size_(window_messages), stride_(window_messages - overlap_messages) {}

  // Counts one new message; returns the window it completes, if any.
  std::optional<WindowRange> on_message(WindowState& state) const;
  // Closes the session: the tail not yet covered, if any.
  std::optional<WindowRange> on_session_end(WindowState& state) const;

  int size() const { return size_; }
  int stride() const { return stride_; }

 private:
  int size_;
  int stride_;
};

struct SegmentLine {
  std::string speaker;
  std::string text;
};

// "[2023-05-08T13:56:00Z Monday 8 May 2023]" then "<Speaker>: <text>" per message.
std::string format_segment_text(std::int64_t session_start_unix_ns, const std::vector<SegmentLine>& lines);
std::string format_iso_utc(std::int64_t unix_ns);
std::string format_readable_date(std::int64_t unix_ns);  // "Monday 8 May 2023" (UTC)
// What the embedder sees of a segment: the message texts without the date line and the
// "<Speaker>: " labels. Inside one user's space every window carries the same two names on every
// line; embedded, they would dominate each vector and make all windows look alike.
std::string segment_embedding_text(std::string_view segment_text);

}  // namespace nadine::memory
