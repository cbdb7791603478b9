#include "nadine/agent/turn_journal.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "nadine/common/log.h"

namespace nadine::agent {

namespace {

Error io_error(const std::string& what, const std::string& path) {
  return make_error(ErrorCode::kIo, what + " " + path + ": " + std::strerror(errno));
}

// write(2) until everything is out; EINTR and short writes are retried.
bool write_all(int fd, const std::string& data) {
  std::size_t done = 0;
  while (done < data.size()) {
    const ssize_t n = ::write(fd, data.data() + done, data.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    done += static_cast<std::size_t>(n);
  }
  return true;
}

// A rename is durable only once the folder that holds the name is synced.
void sync_parent_folder(const std::string& path) {
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  const std::string folder = parent.empty() ? std::string(".") : parent.string();
  const int dir = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir < 0) return;
  (void)::fsync(dir);
  ::close(dir);
}

}  // namespace

std::string turn_to_json_line(const TurnOut& t) {
  return nlohmann::json{{"turn_id", t.turn_id},       {"user_id", t.user_id}, {"session_id", t.session_id},
                        {"role", t.role},             {"text", t.text},       {"stamp_unix_ns", t.stamp_unix_ns},
                        {"session_end", t.session_end}}
      .dump();
}

Result<TurnOut> turn_from_json_line(const std::string& line) {
  const auto j = nlohmann::json::parse(line, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return make_error(ErrorCode::kMalformed, "not a JSON object");
  try {
    TurnOut t;
    t.turn_id = j.at("turn_id").get<std::string>();
    t.user_id = j.at("user_id").get<std::string>();
    t.session_id = j.at("session_id").get<std::string>();
    t.role = j.at("role").get<std::string>();
    t.text = j.at("text").get<std::string>();
    t.stamp_unix_ns = j.at("stamp_unix_ns").get<Nanos>();
    t.session_end = j.value("session_end", false);
    if (t.turn_id.empty()) return make_error(ErrorCode::kMalformed, "empty turn_id");
    return t;
  } catch (const nlohmann::json::exception& e) {
    return make_error(ErrorCode::kMalformed, e.what());
  }
}

TurnJournal::TurnJournal(std::string path, TurnJournalOptions options) : path_(std::move(path)), options_(options) {}

TurnJournal::~TurnJournal() {
  if (fd_ >= 0) ::close(fd_);
}

Result<std::unique_ptr<TurnJournal>> TurnJournal::open(const std::string& path, TurnJournalOptions options) {
  if (options.keep_turns == 0) return make_error(ErrorCode::kInvalidArgument, "turn journal: keep_turns must be > 0");
  if (path.empty()) return make_error(ErrorCode::kInvalidArgument, "turn journal: no path");
  std::unique_ptr<TurnJournal> journal(new TurnJournal(path, options));
  if (auto loaded = journal->load(); !loaded) return loaded.error();
  return journal;
}

Status TurnJournal::load() {
  std::lock_guard lock(mutex_);
  bool existed = false;
  bool ends_with_newline = true;
  {
    std::ifstream in(path_, std::ios::binary);
    existed = in.is_open();
    std::size_t number = 0;
    for (std::string line; std::getline(in, line);) {
      ++number;
      ++lines_in_file_;
      ends_with_newline = !in.eof();
      if (line.empty()) continue;
      auto turn = turn_from_json_line(line);
      if (!turn) {
        ++skipped_lines_;
        log::warn("turn journal {}: line {} skipped ({})", path_, number, turn.error().message);
        continue;
      }
      kept_.push_back({*turn, line});
      if (kept_.size() > options_.keep_turns) kept_.pop_front();
    }
    if (existed && in.bad()) return io_error("cannot read", path_);
  }
  // A clean file again: no corrupt or torn line that the next append would be glued to, and no
  // more than the kept turns.
  if (skipped_lines_ > 0 || !ends_with_newline || lines_in_file_ > 2 * options_.keep_turns) {
    if (auto rewritten = rewrite_locked(); !rewritten) return rewritten;
  }
  if (auto opened = open_for_append(); !opened) return opened;
  if (!existed) sync_parent_folder(path_);
  return {};
}

Status TurnJournal::open_for_append() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = ::open(path_.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_CLOEXEC, 0600);
  if (fd_ < 0) return io_error("cannot open", path_);
  return {};
}

Status TurnJournal::rewrite_locked() {
  const std::string tmp = path_ + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
  if (fd < 0) return io_error("cannot create", tmp);
  std::string body;
  for (const auto& e : kept_) {
    body += e.line;
    body += '\n';
  }
  const bool written = write_all(fd, body) && ::fsync(fd) == 0;
  const int saved_errno = errno;
  ::close(fd);
  if (!written) {
    errno = saved_errno;
    Error error = io_error("cannot write", tmp);
    ::unlink(tmp.c_str());
    return error;
  }
  if (::rename(tmp.c_str(), path_.c_str()) != 0) {
    Error error = io_error("cannot rename onto", path_);
    ::unlink(tmp.c_str());
    return error;
  }
  sync_parent_folder(path_);
  lines_in_file_ = kept_.size();
  // The descriptor still points at the replaced file: reopen the new one.
  if (fd_ >= 0) return open_for_append();
  return {};
}

Status TurnJournal::append(const TurnOut& turn) { return append(std::vector<TurnOut>{turn}); }

Status TurnJournal::append(const std::vector<TurnOut>& turns) {
  if (turns.empty()) return {};
  std::vector<Entry> entries;
  entries.reserve(turns.size());
  std::string lines;
  for (const auto& t : turns) {
    entries.push_back({t, turn_to_json_line(t)});
    lines += entries.back().line;
    lines += '\n';
  }
  std::lock_guard lock(mutex_);
  if (fd_ < 0) return make_error(ErrorCode::kIo, "turn journal " + path_ + " is not open");
  const off_t before = ::lseek(fd_, 0, SEEK_END);
  if (!write_all(fd_, lines)) {
    Error error = io_error("cannot append to", path_);
    // No half line for the next append to be glued to.
    if (before >= 0) (void)::ftruncate(fd_, before);
    return error;
  }
  if (::fdatasync(fd_) != 0) return io_error("cannot sync", path_);
  lines_in_file_ += entries.size();
  for (auto& e : entries) {
    kept_.push_back(std::move(e));
    if (kept_.size() > options_.keep_turns) kept_.pop_front();
  }
  if (lines_in_file_ > 2 * options_.keep_turns) {
    // The turns are on disk already; a failed compaction only leaves a longer file.
    if (auto compacted = rewrite_locked(); !compacted) {
      log::warn("turn journal compaction failed: {}", compacted.error().message);
    }
  }
  return {};
}

std::vector<TurnOut> TurnJournal::recent(Nanos now_unix_ns) const {
  std::lock_guard lock(mutex_);
  std::vector<TurnOut> out;
  out.reserve(kept_.size());
  for (const auto& e : kept_) {
    if (options_.max_age_ns > 0 && e.turn.stamp_unix_ns < now_unix_ns - options_.max_age_ns) continue;
    out.push_back(e.turn);
  }
  return out;
}

Status TurnJournal::forget(const std::string& user_id) {
  std::lock_guard lock(mutex_);
  const auto before = kept_.size();
  std::erase_if(kept_, [&](const Entry& e) { return e.turn.user_id == user_id; });
  // Older lines beyond the kept ones may name the user too: rewrite even when none was kept.
  if (kept_.size() == before && lines_in_file_ == kept_.size()) return {};
  return rewrite_locked();
}

std::size_t TurnJournal::lines_in_file() const {
  std::lock_guard lock(mutex_);
  return lines_in_file_;
}

}  // namespace nadine::agent
