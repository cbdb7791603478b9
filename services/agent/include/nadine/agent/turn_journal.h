#pragma once
// The journal of the dialogue turns the agent publishes (one JSON line each, on disk before the
// turn goes out). A DDS writer keeps its transient-local history in memory only: if the agent dies
// before a restarted memory-store has matched it, those turns would be gone. At start the agent
// republishes the journal's most recent turns; memory-store ingests by turn id, so the ones it
// already has are no-ops.
//
// The file never grows without bound: past twice the kept count it is rewritten with the newest
// turns only (temp file, fsync, rename, fsync of the folder), so a crash leaves either the old or
// the new file, never half of one. Lines that do not parse (a torn last write) are skipped with a
// warning, and the file is rewritten clean at open so the next append starts on a fresh line.
#include <cstddef>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "nadine/agent/types.h"
#include "nadine/common/clock.h"
#include "nadine/common/result.h"

namespace nadine::agent {

struct TurnJournalOptions {
  std::size_t keep_turns = 200;  // turns kept for the replay; must be > 0
  Nanos max_age_ns = 0;          // 0: any age; else older turns (by their stamp) are not replayed
};

class TurnJournal {
 public:
  // Opens `path` (created if missing) and loads its most recent turns. Fails when the file cannot
  // be read or opened for appending, or when keep_turns is 0.
  static Result<std::unique_ptr<TurnJournal>> open(const std::string& path, TurnJournalOptions options);
  ~TurnJournal();
  TurnJournal(const TurnJournal&) = delete;
  TurnJournal& operator=(const TurnJournal&) = delete;

  // Appends one turn and returns once it is on disk (write + fdatasync). Compacts the file when
  // it holds more than twice keep_turns lines. Thread safe.
  Status append(const TurnOut& turn);
  // Several turns with one write and one fdatasync (group commit), in order.
  Status append(const std::vector<TurnOut>& turns);

  // The kept turns, oldest first: at most keep_turns, and none older than max_age before
  // `now_unix_ns` when an age is set.
  std::vector<TurnOut> recent(Nanos now_unix_ns) const;

  // A person was forgotten: their turns leave the journal (rewritten at once), so a restart never
  // republishes what memory-store has deleted.
  Status forget(const std::string& user_id);

  std::size_t lines_in_file() const;
  std::size_t skipped_lines() const { return skipped_lines_; }  // corrupt lines found at open
  const std::string& path() const { return path_; }

 private:
  struct Entry {
    TurnOut turn;
    std::string line;  // the JSON, without the newline
  };
  TurnJournal(std::string path, TurnJournalOptions options);
  Status load();
  Status open_for_append();
  Status rewrite_locked();  // atomically replaces the file with `kept_`

  std::string path_;
  TurnJournalOptions options_;
  mutable std::mutex mutex_;
  std::deque<Entry> kept_;  // the newest keep_turns entries, oldest first
  std::size_t lines_in_file_ = 0;
  std::size_t skipped_lines_ = 0;
  int fd_ = -1;
};

// One turn as a journal line and back (exposed for tests).
std::string turn_to_json_line(const TurnOut& turn);
Result<TurnOut> turn_from_json_line(const std::string& line);

}  // namespace nadine::agent
