#pragma once
// Helpers shared by the memory store tests: a fresh data dir per test, turns, a manual wall clock.
#include <filesystem>
#include <string>
#include <vector>

#include "nadine/common/clock.h"
#include "nadine/memory/memory_store.h"

namespace nadine::memory::testing {

inline std::filesystem::path fresh_dir(const std::string& name) {
  auto dir = std::filesystem::path(NADINE_BINARY_DIR) / "test-tmp" / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

inline MemoryConfig test_config(const std::filesystem::path& dir) {
  MemoryConfig c;
  c.data_dir = dir.string();
  c.snapshot_every = 4;
  return c;
}

constexpr std::int64_t kDay0 = 1683554160LL * 1'000'000'000LL;  // 2023-05-08T13:56:00Z

inline TurnInput turn(const std::string& user, const std::string& session, int n, const std::string& text,
                      bool end = false) {
  TurnInput t;
  t.turn_id = user + "/" + session + "/" + std::to_string(n);
  t.user_id = user;
  t.session_id = session;
  t.role = n % 2 == 0 ? "user" : "assistant";
  t.text = text;
  t.stamp_ns = kDay0 + static_cast<std::int64_t>(n) * 1'000'000'000LL;
  t.session_end = end;
  return t;
}

}  // namespace nadine::memory::testing
