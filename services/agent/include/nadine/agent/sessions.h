#pragma once
// Sessions: one per presence of a user. A session begins when the user is recognised or
// enrolled (or first speaks) and ends when they have been gone for the configured time or said
// goodbye. Names people tell the robot are kept in a small directory that survives restarts.
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "nadine/agent/agent_config.h"
#include "nadine/agent/ports.h"
#include "nadine/agent/types.h"
#include "nadine/common/clock.h"

namespace nadine::agent {

struct Session {
  std::string id;
  std::string user_id;
  Nanos started = 0;
  std::vector<ChatMessage> history;  // user/assistant messages of this session
  int exchanges = 0;
};

// user id -> name, persisted as JSON lines in `path` ("" keeps it in memory only).
class UserDirectory {
 public:
  explicit UserDirectory(std::string path = "");
  std::string name_of(const std::string& user_id) const;
  void set_name(const std::string& user_id, const std::string& name);
  void forget(const std::string& user_id);

 private:
  void save() const;
  std::string path_;
  std::map<std::string, std::string> names_;
};

// "my name is Mei", "I'm Mei", "call me Mei" -> "Mei"; "" when the utterance tells no name.
std::string extract_told_name(const std::string& utterance);
bool is_farewell(const std::string& utterance);

class SessionManager {
 public:
  struct Change {
    enum class Kind { kStarted, kEnded };
    Kind kind = Kind::kStarted;
    Session session;
    bool returning = false;  // kStarted: the user was seen in an earlier session
  };

  SessionManager(const AgentConfig& config, const Clock& clock);
  // Presence from perception/user_state.
  std::vector<Change> on_user_state(const UserInfo& user);
  // Ends sessions of users gone longer than the timeout.
  std::vector<Change> tick();
  // The session of `user_id`, begun now if there is none (someone who speaks is present).
  Session& session_for(const std::string& user_id, std::vector<Change>* changes = nullptr);
  std::optional<Change> end(const std::string& user_id);
  bool has_session(const std::string& user_id) const { return sessions_.count(user_id) > 0; }
  // The session of `user_id`, or nullptr; never begins one.
  const Session* find(const std::string& user_id) const {
    auto it = sessions_.find(user_id);
    return it == sessions_.end() ? nullptr : &it->second;
  }
  // The user perception says is active, else the last one who spoke.
  std::string active_user() const;
  UserInfo user(const std::string& user_id) const;
  void mark_known(const std::string& user_id) { known_before_[user_id] = true; }
  void forget(const std::string& user_id);

 private:
  std::string new_session_id(const std::string& user_id);
  const AgentConfig& config_;
  const Clock& clock_;
  std::map<std::string, Session> sessions_;
  std::map<std::string, UserInfo> users_;
  std::map<std::string, Nanos> gone_since_;
  std::map<std::string, bool> known_before_;
  std::string last_speaker_;
  int counter_ = 0;
};

}  // namespace nadine::agent
