#include <catch2/catch.hpp>

#include "nadine/memory/episode_windows.h"

using namespace nadine::memory;

namespace {
std::vector<WindowRange> feed(int messages, bool end, WindowState& state) {
  EpisodeWindower w(10, 2);
  std::vector<WindowRange> out;
  for (int i = 0; i < messages; ++i)
    if (auto r = w.on_message(state)) out.push_back(*r);
  if (end)
    if (auto r = w.on_session_end(state)) out.push_back(*r);
  return out;
}
}  // namespace

TEST_CASE("windows of ten messages with a stride of eight", "[windows]") {
  WindowState s;
  const auto windows = feed(26, false, s);
  CHECK(windows == std::vector<WindowRange>{{0, 10}, {8, 18}, {16, 26}});
}

TEST_CASE("the ninth message completes nothing, the tenth completes the first window", "[windows]") {
  WindowState s;
  CHECK(feed(9, false, s).empty());
  EpisodeWindower w;
  auto r = w.on_message(s);
  REQUIRE(r);
  CHECK(*r == WindowRange{0, 10});
}

TEST_CASE("session end flushes the uncovered tail with its overlap", "[windows]") {
  WindowState s;
  const auto windows = feed(13, true, s);
  CHECK(windows == std::vector<WindowRange>{{0, 10}, {8, 13}});
}

TEST_CASE("a short session becomes one short segment", "[windows]") {
  WindowState s;
  CHECK(feed(3, true, s) == std::vector<WindowRange>{{0, 3}});
}

TEST_CASE("no tail when only the overlap messages remain", "[windows]") {
  WindowState s;
  // 18 messages: windows [0,10) and [8,18); nothing uncovered.
  CHECK(feed(18, true, s) == std::vector<WindowRange>{{0, 10}, {8, 18}});
  WindowState t;
  CHECK(feed(10, true, t) == std::vector<WindowRange>{{0, 10}});
}

TEST_CASE("an empty session creates no segment, and ending twice creates nothing more", "[windows]") {
  WindowState s;
  CHECK(feed(0, true, s).empty());
  WindowState t;
  feed(5, true, t);
  EpisodeWindower w;
  CHECK_FALSE(w.on_session_end(t));
}

TEST_CASE("every message of a session is in some window", "[windows]") {
  for (int n = 1; n <= 60; ++n) {
    WindowState s;
    std::vector<int> covered(n, 0);
    for (auto r : feed(n, true, s))
      for (auto i = r.begin; i < r.end; ++i) covered[i]++;
    for (int i = 0; i < n; ++i) CHECK(covered[i] >= 1);
  }
}

TEST_CASE("segment text starts with the ISO session date and one line per message", "[windows]") {
  const std::int64_t stamp = 1683554160LL * 1'000'000'000LL;  // 2023-05-08T13:56:00Z
  CHECK(format_segment_text(stamp, {{"Caroline", "Hey Mel!"}, {"Melanie", "Hi!"}}) ==
        "[2023-05-08T13:56:00Z Monday 8 May 2023]\nCaroline: Hey Mel!\nMelanie: Hi!");
}
