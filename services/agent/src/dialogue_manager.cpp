#include "nadine/agent/dialogue_manager.h"

#include <regex>

#include <future>
#include <optional>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

#include "nadine/agent/contextualise_policy.h"
#include "nadine/agent/speculation.h"
#include "nadine/common/log.h"

namespace nadine::agent {

namespace {

std::string replace_all(std::string text, const std::string& key, const std::string& value) {
  for (std::size_t at = text.find(key); at != std::string::npos; at = text.find(key, at + value.size())) {
    text.replace(at, key.size(), value);
  }
  return text;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  const auto e = s.find_last_not_of(" \t\r\n");
  return b == std::string::npos ? "" : s.substr(b, e - b + 1);
}

// One thing the user said in a memory window ("Mei: I love tea / Nadine: ..."), for a greeting.
std::string user_line_of(const std::string& memory, const std::string& name, const std::string& robot) {
  std::vector<std::string> parts;
  std::string current;
  for (std::size_t i = 0; i < memory.size(); ++i) {
    if (memory[i] == '\n' || memory.compare(i, 3, " / ") == 0) {
      parts.push_back(trim(current));
      current.clear();
      if (memory[i] != '\n') i += 2;
      continue;
    }
    current += memory[i];
  }
  parts.push_back(trim(current));
  for (const auto& p : parts) {
    if (p.empty() || p.front() == '[') continue;  // the window's date header
    const auto colon = p.find(':');
    if (colon == std::string::npos || colon > 32) continue;
    const std::string speaker = trim(p.substr(0, colon));
    if (speaker == robot || speaker == "assistant" || speaker == "Nadine" || speaker == "robot") continue;
    std::string said = trim(p.substr(colon + 1));
    // Something the person told, not a question, a greeting or thanks ("thank you goodbye" is no
    // memory to greet anyone with); a greeting run into the sentence is dropped.
    if (!said.empty() && said.back() == '?') continue;
    static const std::regex leading_greeting(R"(^((hello|hi|hey|oh|well|so)\b[,!.]?\s*)+)", std::regex::icase);
    said = std::regex_replace(said, leading_greeting, "");
    static const std::regex small_talk(
        R"(^((thank|thanks|you|very|much|goodbye|bye|good|morning|evening|night|ok|okay|yes|no|see|later|nadine)\b[,!.]?\s*)+$)",
        std::regex::icase);
    if (std::regex_match(said, small_talk)) continue;
    if (said.size() < 8) continue;
    if (said.size() > 120) said = said.substr(0, 117) + "...";
    return said;
  }
  return "";
}

double ms_between(Nanos a, Nanos b) { return to_millis(b - a); }

}  // namespace

const char* to_string(AgentState state) {
  switch (state) {
    case AgentState::kIdle: return "idle";
    case AgentState::kListening: return "listening";
    case AgentState::kThinking: return "thinking";
    case AgentState::kSpeaking: return "speaking";
  }
  return "idle";
}

struct DialogueManager::TurnContext {
  std::string response_id;
  std::string utterance_id;
  std::string user_id;
  std::string session_id;
  std::uint32_t next_segment = 0;
  std::string streamed;  // text already sent as segments
  std::string last_spoken_text;  // the last non-empty segment: its "finished" ends the speaking
  std::vector<ToolUse> tool_uses;
  Timings timings;
  std::string retrieved_json;
  Nanos started = 0;
  bool first_token_seen = false;
  DialogueSink* out = nullptr;  // the manager's sink, or the speculation holding the turn's output
};

DialogueManager::DialogueManager(AgentConfig config, LlmPort& llm, ToolsPort& tools, MemoryPort& memory,
                                 DialogueSink& sink, const Clock& clock, std::string data_dir)
    : config_(std::move(config)),
      llm_(llm),
      tools_(tools),
      memory_(memory),
      sink_(sink),
      clock_(clock),
      sessions_(config_, clock),
      names_(data_dir.empty() ? "" : data_dir + "/agent_users.jsonl") {}

std::string DialogueManager::new_id(const std::string& prefix) {
  std::lock_guard lock(mutex_);
  return prefix + std::to_string(wall_clock_now() / kNanosPerMilli) + "-" + std::to_string(++id_counter_);
}

void DialogueManager::set_status(AgentState state, const std::string& user_id, const std::string& session_id,
                                 DialogueSink* out) {
  (out ? *out : sink_).on_status(state, user_id, session_id);
}

void DialogueManager::publish_turn(const std::string& user_id, const std::string& session_id, const std::string& role,
                                   const std::string& text, bool session_end, DialogueSink* out) {
  TurnOut t;
  t.turn_id = new_id("turn-");
  t.user_id = user_id;
  t.session_id = session_id;
  t.role = role;
  t.text = text;
  t.stamp_unix_ns = wall_clock_now();
  t.session_end = session_end;
  (out ? *out : sink_).on_turn(t);
}

void DialogueManager::on_affect(const AffectInfo& affect) {
  std::lock_guard lock(mutex_);
  affect_ = affect;
  affect_.known = true;
}

void DialogueManager::on_user_state(const UserInfo& user) {
  std::vector<SessionManager::Change> changes;
  {
    std::lock_guard lock(mutex_);
    changes = sessions_.on_user_state(user);
  }
  for (auto c : changes) {
    if (c.kind != SessionManager::Change::Kind::kStarted) continue;
    UserInfo arrived;
    {
      std::lock_guard lock(mutex_);
      // Someone whose name the robot was told is returning, whatever perception says.
      if (!names_.name_of(c.session.user_id).empty()) c.returning = true;
      arrived = sessions_.user(c.session.user_id);
    }
    greet(arrived, c.returning, c.session);
  }
  end_sessions(changes);
}

void DialogueManager::on_forget(const std::string& user_id) {
  std::lock_guard lock(mutex_);
  sessions_.forget(user_id);
  names_.forget(user_id);
}

void DialogueManager::tick() {
  std::vector<SessionManager::Change> changes;
  {
    std::lock_guard lock(mutex_);
    changes = sessions_.tick();
  }
  end_sessions(changes);
}

void DialogueManager::end_sessions(const std::vector<SessionManager::Change>& changes) {
  for (const auto& c : changes) {
    if (c.kind != SessionManager::Change::Kind::kEnded) continue;
    // An event turn closes the session's partial memory window, so no turn is left out.
    publish_turn(c.session.user_id, c.session.id, "event", "session ended", true);
    log::info("session {} of {} ended after {} exchanges", c.session.id, c.session.user_id, c.session.exchanges);
  }
}

void DialogueManager::greet(const UserInfo& user, bool returning, const Session& session) {
  std::string name;
  {
    std::lock_guard lock(mutex_);
    name = user.name.empty() ? names_.name_of(user.user_id) : user.name;
  }
  std::string text;
  if (returning && config_.greet_returning_users && !name.empty()) {
    text = replace_all(config_.greeting_returning, "{name}", name);
    if (config_.use_memory) {
      auto memories = memory_.retrieve(user.user_id, name + " told me", 3, MemoryKind::kEpisodic, true,
                                       std::chrono::milliseconds(config_.retrieve_timeout_ms));
      if (memories && !memories->empty()) {
        // The newest window first (recency re-rank); take one thing the person said in it.
        std::string said;
        for (const auto& m : *memories) {
          said = user_line_of(m.text, name, config_.robot_name);
          if (!said.empty()) break;
        }
        if (!said.empty()) text += " " + replace_all(config_.greeting_recall, "{memory}", said);
      }
    }
  } else if (!returning && config_.greet_new_users) {
    text = replace_all(config_.greeting_new, "{robot}", config_.robot_name);
  }
  if (text.empty()) return;
  TurnContext turn;
  turn.response_id = new_id("resp-");
  turn.user_id = user.user_id;
  turn.session_id = session.id;
  turn.started = clock_.now();
  FinalAnswer answer;
  answer.response = text;
  answer.emotion = "happiness";
  answer.intensity = returning ? 0.5 : 0.3;
  answer.cause = user.user_id;
  answer.category = "greeting";
  answer.gesture = "wave";
  publish_reply(turn, answer);
  {
    std::lock_guard lock(mutex_);
    sessions_.session_for(user.user_id).history.push_back({"assistant", text, {}, ""});
  }
  publish_turn(user.user_id, session.id, "assistant", text, false);
  set_status(AgentState::kSpeaking, user.user_id, session.id);
}

std::vector<ToolDefinition> DialogueManager::enabled_tools() {
  {
    std::lock_guard lock(mutex_);
    if (tools_fetched_ >= 0 && clock_.now() - tools_fetched_ < 60 * kNanosPerSecond) return tools_cache_;
  }
  auto listed = tools_.list(std::chrono::milliseconds(500));
  std::lock_guard lock(mutex_);
  if (listed) {
    tools_cache_ = *listed;
    tools_fetched_ = clock_.now();
  } else {
    log::warn("tools unavailable: {}", listed.error().message);
  }
  return tools_cache_;
}

LlmRequest DialogueManager::final_request(const std::vector<ChatMessage>& messages) const {
  LlmRequest r;
  r.messages = messages;
  r.response_schema_json = answer_schema_json(config_);
  r.response_schema_name = "robot_reply";
  return r;
}

void DialogueManager::emit_segment(TurnContext& turn, const std::string& raw, bool last, const FinalAnswer* answer) {
  const std::string text = sanitize_for_speech(raw);
  if (text.empty() && !last) return;
  ResponseSegment s;
  s.response_id = turn.response_id;
  s.utterance_id = turn.utterance_id;
  s.user_id = turn.user_id;
  s.segment_index = turn.next_segment++;
  s.is_last_segment = last;
  s.text = text;
  if (last && answer) {
    s.emotion = answer->emotion;
    s.intensity = answer->intensity;
    s.cause_user_id = answer->cause == "none" ? "" : turn.user_id;
    s.category = answer->category;
    s.gesture = answer->gesture;
    s.tool_calls = turn.tool_uses;
    turn.timings.total_ms = ms_between(turn.started, clock_.now());
    s.timings = turn.timings;
    s.retrieved_json = turn.retrieved_json;
  }
  if (!last) turn.streamed += raw + " ";
  if (!text.empty()) turn.last_spoken_text = text;
  (turn.out ? *turn.out : sink_).on_segment(s);
}

void DialogueManager::publish_reply(TurnContext& turn, const FinalAnswer& answer) {
  // What was streamed already is a prefix of the answer; send the rest, sentence by sentence.
  std::string rest = answer.response;
  const std::string streamed = trim(turn.streamed);
  if (!streamed.empty() && rest.rfind(streamed, 0) == 0) {
    rest = rest.substr(streamed.size());
  } else if (!streamed.empty()) {
    log::debug("the final answer differs from what was streamed; sending it whole");
  }
  SentenceChunker chunker;
  std::vector<std::string> sentences = chunker.push(rest);
  const std::string tail = chunker.flush();
  if (!tail.empty()) sentences.push_back(tail);
  if (sentences.empty()) sentences.push_back("");
  for (std::size_t i = 0; i + 1 < sentences.size(); ++i) emit_segment(turn, sentences[i], false, nullptr);
  emit_segment(turn, sentences.back(), true, &answer);
  std::lock_guard lock(mutex_);
  speaking_response_ = turn.response_id;
  speaking_last_text_ = turn.last_spoken_text;
}

void DialogueManager::on_speech_finished(const std::string& response_id, bool interrupted, const std::string& text) {
  std::string user;
  {
    std::lock_guard lock(mutex_);
    if (response_id != speaking_response_) return;
    // animation-engine says "finished" after each segment: the robot is still speaking until the
    // last one (or an interruption) is over.
    if (!interrupted && text != speaking_last_text_) return;
    speaking_response_.clear();
    user = sessions_.active_user();
  }
  set_status(AgentState::kIdle, user, "");
}

bool DialogueManager::on_user_speaks_over() {
  std::string user;
  {
    std::lock_guard lock(mutex_);
    if (speaking_response_.empty()) return false;
    // Its "interrupted" then finds no response speaking and leaves the status at listening.
    speaking_response_.clear();
    counters_.barge_ins++;
    user = sessions_.active_user();
  }
  set_status(AgentState::kListening, user, "");
  return true;
}

void DialogueManager::handle_utterance(const UtteranceIn& utterance, const CancelToken& cancel,
                                       Speculation* speculation) {
  const std::string text = trim(utterance.text);
  if (!utterance.is_final || text.empty()) return;
  TurnContext turn;
  turn.started = clock_.now();
  turn.response_id = new_id("resp-");
  turn.utterance_id = utterance.utterance_id;
  turn.out = speculation;
  DialogueSink* const out = speculation;  // null: straight to sink_
  const std::string user_id = utterance.user_id.empty() ? "u-guest" : utterance.user_id;
  turn.user_id = user_id;
  const Nanos deadline = turn.started + millis(config_.turn_budget_ms);
  auto remaining = [&]() { return std::chrono::milliseconds(std::max<long>(0, (deadline - clock_.now()) / kNanosPerMilli)); };

  std::vector<ChatMessage> history;
  PromptInputs inputs;
  std::vector<SessionManager::Change> changes;
  const std::string told = extract_told_name(text);
  // What the turn changes in the dialogue's state: at once for a final utterance, only once
  // confirmed for a speculative one.
  bool committed = false;
  auto commit = [&]() {
    if (committed) return;
    committed = true;
    std::lock_guard lock(mutex_);
    counters_.turns++;
    Session& session = sessions_.session_for(user_id);
    session.history.push_back({"user", text, {}, ""});  // stays, even if the answer is cut off
    if (!told.empty()) names_.set_name(user_id, told);
    session.exchanges++;
  };
  {
    std::lock_guard lock(mutex_);
    if (speculation) counters_.speculations++;
    // A session begun here holds nothing until the turn commits: beginning one stores nothing.
    Session& session = sessions_.session_for(user_id, &changes);
    turn.session_id = session.id;
    history = session.history;
    inputs.user = sessions_.user(user_id);
    if (inputs.user.name.empty()) inputs.user.name = names_.name_of(user_id);
    if (!told.empty()) inputs.user.name = told;
    // A session begun by this utterance knows whether the user was seen before; an ongoing one
    // is with someone the robot knows by now.
    inputs.returning_user = !inputs.user.is_new && (changes.empty() || changes.front().returning);
    inputs.affect = affect_;
  }
  if (!speculation) commit();
  // A speculative turn learns here whether it is to be spoken; false: it leaves no trace.
  auto decided_to_speak = [&]() {
    if (!speculation) return true;
    const auto outcome = speculation->wait(cancel, std::chrono::milliseconds(config_.speculation_timeout_ms));
    if (outcome != Speculation::Outcome::kConfirmed) {
      std::lock_guard lock(mutex_);
      counters_.speculations_cancelled++;
      return false;
    }
    commit();
    return true;
  };
  publish_turn(user_id, turn.session_id, "user", text, false, out);
  set_status(AgentState::kThinking, user_id, turn.session_id, out);

  // 1-2. Contextualise and retrieve (memory.md §4-5). The rewrite costs a whole LLM round trip
  // before retrieval, so `auto` rewrites only an utterance that refers back to the conversation,
  // and then retrieves with the raw utterance meanwhile: the rewrite can only add passages.
  using PassageList = Result<std::vector<Passage>>;
  struct Retrieval {
    std::future<PassageList> knowledge;
    std::future<PassageList> episodic;
  };
  // Knowledge and this user's memories, in parallel, for one query.
  auto start_retrieval = [&](std::string query_text) {
    const auto budget = std::min(remaining(), std::chrono::milliseconds(config_.retrieve_timeout_ms));
    Retrieval r;
    r.knowledge = std::async(std::launch::async, [this, user_id, query_text, budget]() -> PassageList {
      if (!config_.use_knowledge || config_.knowledge_k == 0) return std::vector<Passage>{};
      return memory_.retrieve(user_id, query_text, config_.knowledge_k, MemoryKind::kKnowledge, false, budget);
    });
    r.episodic = std::async(std::launch::async, [this, user_id, query_text, budget]() -> PassageList {
      if (!config_.use_memory || config_.episodic_k == 0) return std::vector<Passage>{};
      return memory_.retrieve(user_id, query_text, config_.episodic_k, MemoryKind::kEpisodic, false, budget);
    });
    return r;
  };
  const RewritePlan plan = plan_rewrite(config_.contextualise, !history.empty(), text);
  std::string query = text;
  std::optional<Retrieval> raw_retrieval;
  if (plan != RewritePlan::kSequential) raw_retrieval = start_retrieval(text);
  const Nanos t_ctx = clock_.now();
  if (plan != RewritePlan::kNone) {
    LlmRequest r;
    r.messages = build_contextualiser(trim_history(history, config_.history_token_budget), text);
    r.temperature = 0;
    r.max_tokens = 64;
    auto rewrite = llm_.chat(r, [](std::string_view) {}, cancel,
                             std::min(remaining(), std::chrono::milliseconds(config_.contextualise_timeout_ms)));
    if (rewrite) query = clean_rewrite(rewrite->text, text);
    turn.timings.contextualise_ms = ms_between(t_ctx, clock_.now());
  }
  // Retrieve time: what the turn waits for retrieval once the rewrite is done.
  const Nanos t_ret = clock_.now();
  std::optional<Retrieval> rewritten_retrieval;
  if (query != text || plan == RewritePlan::kSequential) rewritten_retrieval = start_retrieval(query);
  // One kind's passages: the raw and the rewritten query's lists merged; a failed one is left out.
  auto gather = [&](std::future<PassageList> Retrieval::*kind, std::vector<Passage>& out, int k, const char* what) {
    std::vector<std::vector<Passage>> lists;
    std::string error;
    for (std::optional<Retrieval>* r : {&raw_retrieval, &rewritten_retrieval}) {
      if (!*r) continue;
      PassageList result = ((**r).*kind).get();
      if (result) {
        lists.push_back(std::move(*result));
      } else {
        error = result.error().message;
      }
    }
    if (lists.empty()) {
      log::warn("{} retrieval failed: {}", what, error);
      return;
    }
    out = lists.size() == 1 ? lists.front() : merge_passages(lists[0], lists[1], k);
  };
  gather(&Retrieval::knowledge, inputs.knowledge, config_.knowledge_k, "knowledge");
  gather(&Retrieval::episodic, inputs.episodic, config_.episodic_k, "memory");
  turn.timings.retrieve_ms = ms_between(t_ret, clock_.now());
  {
    nlohmann::json retrieved = {{"query", query}, {"knowledge", nlohmann::json::array()}, {"memories", nlohmann::json::array()}};
    for (const auto& p : inputs.knowledge) retrieved["knowledge"].push_back({{"source", p.source}, {"text", p.text.substr(0, 300)}});
    for (const auto& p : inputs.episodic) retrieved["memories"].push_back({{"id", p.id}, {"text", p.text.substr(0, 300)}});
    // The 300-byte cut can split a UTF-8 character: replace it rather than throw.
    turn.retrieved_json = retrieved.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  }

  // 3. The prompt.
  std::vector<ToolDefinition> tools;
  if (config_.use_tools && config_.max_tool_calls > 0) tools = enabled_tools();
  inputs.tools = tools;
  inputs.history = history;
  inputs.utterance = text;
  inputs.now_text = format_unix_time(wall_clock_now());
  std::vector<ChatMessage> messages = build_prompt(config_, inputs);
  // The same facts as data, beside the prompt text, for backends that do not read prose.
  const LlmContext context = build_context(config_, inputs, query);
  {
    std::lock_guard lock(mutex_);
    last_prompt_ = messages;
  }

  // 4. The ReAct loop.
  ResponseStreamExtractor extractor;
  SentenceChunker chunker;
  auto on_text = [&](std::string_view delta) {
    if (!turn.first_token_seen) {
      turn.first_token_seen = true;
      turn.timings.first_token_ms = ms_between(turn.started, clock_.now());
    }
    if (extractor.finished()) return;
    for (const auto& sentence : chunker.push(extractor.feed(delta))) {
      emit_segment(turn, sentence, false, nullptr);
      set_status(AgentState::kSpeaking, user_id, turn.session_id, out);
    }
  };
  const bool native = config_.tool_mode == "native";
  int llm_calls = 0;
  int tool_calls = 0;
  std::string final_text;
  bool timed_out = false;
  bool failed = false;
  Nanos tools_time = 0;
  auto run_tool = [&](const ToolCall& call) -> std::string {
    const Nanos t = clock_.now();
    ToolUse use{call.name, call.arguments_json, "", 0};
    ToolOutcome out;
    if (tool_calls >= config_.max_tool_calls) {
      out.content = "The tool limit for this turn is reached; answer from what you know.";
      out.error = "limit";
    } else {
      ++tool_calls;
      out = tools_.invoke(call, std::min(remaining(), std::chrono::milliseconds(config_.tool_timeout_ms)));
    }
    use.error = out.error;
    use.elapsed_ms = ms_between(t, clock_.now());
    tools_time += clock_.now() - t;
    turn.tool_uses.push_back(use);
    std::lock_guard lock(mutex_);
    counters_.tool_calls++;
    if (!out.error.empty()) counters_.tool_errors++;
    char id[17];
    std::snprintf(id, sizeof(id), "%016llx", static_cast<unsigned long long>(boundary_rng_()));
    return wrap_untrusted(out.content, id);
  };
  while (!cancel.cancelled()) {
    if (remaining().count() <= 0) {
      timed_out = true;
      break;
    }
    LlmRequest request;
    request.messages = messages;
    request.context = context;
    const bool may_use_tools = !tools.empty() && tool_calls < config_.max_tool_calls && llm_calls + 1 < config_.max_llm_calls;
    if (native && may_use_tools) {
      request.tools = tools;
      request.tool_choice = "auto";
    } else if (native && !tools.empty()) {
      request.tool_choice = "none";
    }
    if (!native) request.stop = {"\nObservation"};
    auto reply = llm_.chat(request, on_text, cancel, std::min(remaining(), std::chrono::milliseconds(config_.llm_timeout_ms)));
    ++llm_calls;
    if (!reply) {
      if (reply.error().code == ErrorCode::kCancelled || cancel.cancelled()) break;
      if (reply.error().code == ErrorCode::kTimeout) {
        timed_out = true;
      } else {
        failed = true;
      }
      log::warn("LLM call failed: {}", reply.error().describe());
      std::lock_guard lock(mutex_);
      counters_.llm_errors++;
      break;
    }
    if (native && !reply->tool_calls.empty()) {
      messages.push_back({"assistant", reply->text, reply->tool_calls, ""});
      for (const auto& call : reply->tool_calls) messages.push_back({"tool", run_tool(call), {}, call.id});
      if (llm_calls >= config_.max_llm_calls) break;
      continue;
    }
    if (!native) {
      const ReactStep step = parse_react(reply->text);
      if (step.kind == ReactStep::Kind::kAction && may_use_tools) {
        ToolCall call{"react-" + std::to_string(tool_calls), step.action, ""};
        // The text format gives one input: pass it as the tool's first required argument.
        std::string first_arg = "query";
        for (const auto& t : tools) {
          if (t.name != step.action) continue;
          auto schema = nlohmann::json::parse(t.parameters_json_schema, nullptr, false);
          if (!schema.is_discarded() && schema.contains("required") && !schema["required"].empty())
            first_arg = schema["required"][0].get<std::string>();
        }
        auto input = nlohmann::json::parse(step.action_input, nullptr, false);
        call.arguments_json = input.is_object() ? input.dump() : nlohmann::json{{first_arg, step.action_input}}.dump();
        messages.push_back({"assistant", reply->text, {}, ""});
        messages.push_back({"user", "Observation: " + run_tool(call) + "\nThought:", {}, ""});
        if (llm_calls >= config_.max_llm_calls) break;
        continue;
      }
      if (step.kind == ReactStep::Kind::kInvalid && llm_calls < config_.max_llm_calls &&
          reply->text.find('{') == std::string::npos) {
        messages.push_back({"assistant", reply->text, {}, ""});
        messages.push_back({"user", "Observation: " + step.error + "\nThought:", {}, ""});
        continue;
      }
      final_text = step.kind == ReactStep::Kind::kFinal ? step.final_text : reply->text;
      break;
    }
    final_text = reply->text;
    break;
  }
  turn.timings.tools_ms = to_millis(tools_time);

  if (cancel.cancelled()) {
    // A speculative turn cancelled before it was confirmed leaves nothing behind.
    if (speculation) {
      speculation->cancel();
      if (speculation->outcome() != Speculation::Outcome::kConfirmed) {
        std::lock_guard lock(mutex_);
        counters_.speculations_cancelled++;
        return;
      }
      commit();
    }
    // Barge-in: what was spoken stays in the history; nothing more is said.
    std::lock_guard lock(mutex_);
    counters_.barge_ins++;
    const std::string spoken = trim(turn.streamed);
    if (!spoken.empty()) sessions_.session_for(user_id).history.push_back({"assistant", spoken + " ...", {}, ""});
    set_status(AgentState::kListening, user_id, turn.session_id, out);
    return;
  }

  // 5. The structured answer: parse, repair once, else a safe reply.
  FinalAnswer answer;
  Result<FinalAnswer> parsed = make_error(ErrorCode::kMalformed, "no answer");
  if (!final_text.empty()) parsed = parse_final_answer(final_text, config_.gestures);
  if (!parsed && !final_text.empty() && !timed_out && remaining().count() > 0) {
    {
      std::lock_guard lock(mutex_);
      counters_.repairs++;
    }
    std::vector<ChatMessage> repair = messages;
    repair.push_back({"assistant", final_text, {}, ""});
    repair.push_back({"user", "Return exactly this answer as the JSON object described.", {}, ""});
    auto fixed = llm_.chat(final_request(repair), [](std::string_view) {}, cancel,
                           std::min(remaining(), std::chrono::milliseconds(config_.llm_timeout_ms)));
    if (fixed) parsed = parse_final_answer(fixed->text, config_.gestures);
  }
  if (parsed) {
    answer = *parsed;
    for (const auto& c : answer.corrections) log::warn("answer corrected: {}", c);
  } else {
    std::lock_guard lock(mutex_);
    counters_.fallbacks++;
    if (timed_out) counters_.timeouts++;
    const std::string raw = sanitize_for_speech(final_text);
    const bool looks_json = raw.find('{') != std::string::npos;
    answer.response = timed_out ? config_.timeout_apology : (!raw.empty() && !looks_json ? raw : config_.apology);
    if (failed && raw.empty()) answer.response = config_.apology;
  }
  answer.response = sanitize_for_speech(answer.response);
  if (answer.response.empty()) answer.response = config_.apology;
  if (is_farewell(text) && answer.category == "other") answer.category = "farewell";

  if (!decided_to_speak()) return;
  publish_reply(turn, answer);
  bool end_now = false;
  {
    std::lock_guard lock(mutex_);
    sessions_.session_for(user_id).history.push_back({"assistant", answer.response, {}, ""});
    end_now = answer.category == "farewell" || is_farewell(text);
  }
  publish_turn(user_id, turn.session_id, "assistant", answer.response, false, out);
  set_status(AgentState::kSpeaking, user_id, turn.session_id, out);
  if (end_now) {
    std::optional<SessionManager::Change> ended;
    {
      std::lock_guard lock(mutex_);
      ended = sessions_.end(user_id);
    }
    if (ended) end_sessions({*ended});
  }
}

std::vector<ChatMessage> DialogueManager::last_prompt() const {
  std::lock_guard lock(mutex_);
  return last_prompt_;
}

AgentCounters DialogueManager::counters() const {
  std::lock_guard lock(mutex_);
  return counters_;
}

std::vector<ChatMessage> DialogueManager::history_of(const std::string& user_id) const {
  std::lock_guard lock(mutex_);
  const Session* session = sessions_.find(user_id);
  return session ? session->history : std::vector<ChatMessage>{};
}

}  // namespace nadine::agent
