#include "nadine/agent/sessions.h"

#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>

namespace nadine::agent {

UserDirectory::UserDirectory(std::string path) : path_(std::move(path)) {
  if (path_.empty()) return;
  std::ifstream in(path_);
  for (std::string line; std::getline(in, line);) {
    auto j = nlohmann::json::parse(line, nullptr, false);
    if (j.is_discarded() || !j.contains("user_id")) continue;  // a torn last line is skipped
    if (j.value("forget", false)) {
      names_.erase(j["user_id"].get<std::string>());
    } else {
      names_[j["user_id"].get<std::string>()] = j.value("name", "");
    }
  }
}

std::string UserDirectory::name_of(const std::string& user_id) const {
  auto it = names_.find(user_id);
  return it == names_.end() ? "" : it->second;
}

void UserDirectory::set_name(const std::string& user_id, const std::string& name) {
  if (name_of(user_id) == name) return;
  names_[user_id] = name;
  if (path_.empty()) return;
  std::ofstream out(path_, std::ios::app);
  out << nlohmann::json{{"user_id", user_id}, {"name", name}}.dump() << "\n";
}

void UserDirectory::forget(const std::string& user_id) {
  names_.erase(user_id);
  if (path_.empty()) return;
  save();  // rewrite, so no trace of the name remains in the file
}

void UserDirectory::save() const {
  const std::string tmp = path_ + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    for (const auto& [id, name] : names_) out << nlohmann::json{{"user_id", id}, {"name", name}}.dump() << "\n";
  }
  std::rename(tmp.c_str(), path_.c_str());
}

std::string extract_told_name(const std::string& utterance) {
  static const std::regex kName(R"((?:my name is|my name's|i am|i'm|call me|this is)\s+([A-Za-z][A-Za-z'\-]{1,30}))",
                                std::regex::icase);
  static const std::vector<std::string> kNotNames = {"fine", "good", "ok", "okay", "here", "back", "sorry", "not", "so",
                                                     "very", "a", "an", "the", "just", "happy", "sad", "tired", "great",
                                                     "well", "going", "looking", "from", "doing", "feeling", "glad"};
  std::smatch m;
  if (!std::regex_search(utterance, m, kName)) return "";
  std::string name = m[1].str();
  std::string lower = name;
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (std::find(kNotNames.begin(), kNotNames.end(), lower) != kNotNames.end()) return "";
  name[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(name[0])));
  return name;
}

bool is_farewell(const std::string& utterance) {
  static const std::regex kBye(R"(\b(goodbye|good bye|bye|see you|farewell|have to go|gotta go)\b)", std::regex::icase);
  return std::regex_search(utterance, kBye);
}

SessionManager::SessionManager(const AgentConfig& config, const Clock& clock) : config_(config), clock_(clock) {}

std::string SessionManager::new_session_id(const std::string& user_id) {
  return "s-" + user_id + "-" + std::to_string(wall_clock_now() / kNanosPerMilli) + "-" + std::to_string(++counter_);
}

Session& SessionManager::session_for(const std::string& user_id, std::vector<Change>* changes) {
  last_speaker_ = user_id;
  auto it = sessions_.find(user_id);
  if (it != sessions_.end()) return it->second;
  Session s;
  s.id = new_session_id(user_id);
  s.user_id = user_id;
  s.started = clock_.now();
  const bool returning = known_before_[user_id];
  known_before_[user_id] = true;
  auto& stored = sessions_[user_id] = s;
  if (changes) changes->push_back({Change::Kind::kStarted, stored, returning});
  return stored;
}

std::vector<SessionManager::Change> SessionManager::on_user_state(const UserInfo& user) {
  std::vector<Change> changes;
  UserInfo merged = user;
  if (merged.name.empty()) merged.name = users_[user.user_id].name;
  users_[user.user_id] = merged;
  if (user.present) {
    gone_since_.erase(user.user_id);
    if (!has_session(user.user_id)) {
      // Someone perception enrolled just now is new; whether anyone else is returning is decided
      // by what the robot knows of them (earlier sessions here, a name it was told).
      if (user.is_new) known_before_[user.user_id] = false;
      session_for(user.user_id, &changes);
    }
  } else if (has_session(user.user_id) && !gone_since_.count(user.user_id)) {
    gone_since_[user.user_id] = clock_.now();
  }
  return changes;
}

std::vector<SessionManager::Change> SessionManager::tick() {
  std::vector<Change> changes;
  const Nanos now = clock_.now();
  std::vector<std::string> expired;
  for (const auto& [user, since] : gone_since_) {
    if (now - since >= millis(config_.session_timeout_ms)) expired.push_back(user);
  }
  for (const auto& user : expired) {
    gone_since_.erase(user);
    if (auto c = end(user)) changes.push_back(*c);
  }
  return changes;
}

std::optional<SessionManager::Change> SessionManager::end(const std::string& user_id) {
  auto it = sessions_.find(user_id);
  if (it == sessions_.end()) return std::nullopt;
  Change c{Change::Kind::kEnded, it->second, true};
  sessions_.erase(it);
  return c;
}

std::string SessionManager::active_user() const {
  for (const auto& [id, u] : users_) {
    if (u.present && u.is_active_user) return id;
  }
  return last_speaker_;
}

UserInfo SessionManager::user(const std::string& user_id) const {
  auto it = users_.find(user_id);
  if (it != users_.end()) return it->second;
  UserInfo u;
  u.user_id = user_id;
  return u;
}

void SessionManager::forget(const std::string& user_id) {
  sessions_.erase(user_id);
  users_.erase(user_id);
  gone_since_.erase(user_id);
  known_before_.erase(user_id);
}

}  // namespace nadine::agent
