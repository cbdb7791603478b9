#pragma once
// The SoR-ReAct dialogue manager (agent-llm.md §1): for each final utterance it gathers, rewrites
// the question, retrieves knowledge and this user's memories, builds the prompt, runs the tool
// loop, parses the structured answer and streams the reply out sentence by sentence.
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <random>
#include <string>
#include <vector>

#include "nadine/agent/agent_config.h"
#include "nadine/agent/answer.h"
#include "nadine/agent/ports.h"
#include "nadine/agent/prompt_builder.h"
#include "nadine/agent/sessions.h"
#include "nadine/agent/types.h"
#include "nadine/common/clock.h"

namespace nadine::agent {

// Where the agent's output goes (the DDS adapter in the service, a recorder in tests).
class DialogueSink {
 public:
  virtual ~DialogueSink() = default;
  virtual void on_segment(const ResponseSegment& segment) = 0;
  virtual void on_turn(const TurnOut& turn) = 0;
  virtual void on_status(AgentState state, const std::string& user_id, const std::string& session_id) = 0;
};

struct AgentCounters {
  long turns = 0;
  long llm_errors = 0;
  long timeouts = 0;
  long repairs = 0;
  long fallbacks = 0;
  long tool_calls = 0;
  long tool_errors = 0;
  long barge_ins = 0;
  long speculations = 0;            // tentative finals answered ahead
  long speculations_cancelled = 0;  // of those, dropped unspoken
};

class DialogueManager {
 public:
  DialogueManager(AgentConfig config, LlmPort& llm, ToolsPort& tools, MemoryPort& memory, DialogueSink& sink,
                  const Clock& clock, std::string data_dir = "");

  // Perception and affect (any thread). A user who arrives may be greeted.
  void on_user_state(const UserInfo& user);
  void on_affect(const AffectInfo& affect);
  // A person forgotten (memory/event forget): their sessions, names and history go.
  void on_forget(const std::string& user_id);
  // Ends sessions of users who left; call periodically.
  void tick();
  // Answers one final utterance. Blocking; the adapter runs it on its worker thread. `cancel` is
  // set by barge-in: the LLM stream stops, and what was said stays in the history.
  //
  // With `speculation` (a tentative final, speculation.h) the turn runs at once but everything it
  // sends goes through `speculation`, which holds it until confirmed; the session history, the
  // told name and the counters change only once it is confirmed, and the final answer waits for
  // the decision (at most `speculation_timeout_ms`). Cancelled: nothing is sent, nothing kept.
  void handle_utterance(const UtteranceIn& utterance, const CancelToken& cancel, class Speculation* speculation = nullptr);
  // speech/robot_speech `finished` of one segment (`text`), or `interrupted`: the robot is done
  // speaking at the last segment's finished or at an interruption.
  void on_speech_finished(const std::string& response_id, bool interrupted, const std::string& text);
  // The user started speaking while the robot speaks an answer whose text is already complete
  // (perception/voice_activity): status `listening`, which makes animation-engine cut the speech.
  // (An answer still being generated is cancelled through handle_utterance's token instead.)
  // Returns whether it was a barge-in (the robot was speaking).
  bool on_user_speaks_over();

  // For tests and the dashboard.
  std::vector<ChatMessage> last_prompt() const;
  AgentCounters counters() const;
  std::vector<ChatMessage> history_of(const std::string& user_id) const;

 private:
  struct TurnContext;
  void greet(const UserInfo& user, bool returning, const Session& session);
  std::vector<ToolDefinition> enabled_tools();
  LlmRequest final_request(const std::vector<ChatMessage>& messages) const;
  void publish_reply(TurnContext& turn, const FinalAnswer& answer);
  void emit_segment(TurnContext& turn, const std::string& text, bool last, const FinalAnswer* answer);
  void publish_turn(const std::string& user_id, const std::string& session_id, const std::string& role,
                    const std::string& text, bool session_end, DialogueSink* out = nullptr);
  void end_sessions(const std::vector<SessionManager::Change>& changes);
  std::string new_id(const std::string& prefix);
  void set_status(AgentState state, const std::string& user_id, const std::string& session_id,
                  DialogueSink* out = nullptr);

  AgentConfig config_;
  LlmPort& llm_;
  ToolsPort& tools_;
  MemoryPort& memory_;
  DialogueSink& sink_;
  const Clock& clock_;

  mutable std::mutex mutex_;
  SessionManager sessions_;
  UserDirectory names_;
  AffectInfo affect_;
  std::vector<ChatMessage> last_prompt_;
  AgentCounters counters_;
  std::vector<ToolDefinition> tools_cache_;
  Nanos tools_fetched_ = -1;
  std::string speaking_response_;
  std::string speaking_last_text_;
  long id_counter_ = 0;
  // Spotlighting boundaries must be unpredictable to whoever writes the tool output.
  std::mt19937_64 boundary_rng_{std::random_device{}()};
};

}  // namespace nadine::agent
