#pragma once
// In-memory fakes of the agent's ports, for tests that need no network.
#include <condition_variable>
#include <deque>
#include <map>
#include <mutex>
#include <thread>

#include "nadine/agent/dialogue_manager.h"
#include "nadine/agent/ports.h"

namespace nadine::agent::testing {

struct ScriptedReply {
  std::vector<std::string> chunks;     // text streamed piece by piece
  std::vector<ToolCall> tool_calls;
  ErrorCode error = ErrorCode::kInternal;
  bool fails = false;
  bool wait_for_cancel = false;        // blocks until cancelled (barge-in) or the timeout
};

class FakeLlm : public LlmPort {
 public:
  std::deque<ScriptedReply> replies;
  std::vector<LlmRequest> requests;
  std::atomic<bool> streaming{false};
  std::atomic<int> completed{0};  // replies fully streamed and returned
  ScriptedReply fallback{{"{\"response\": \"Okay.\", \"emotion\": {\"label\": \"neutral\", \"intensity\": 0, \"cause\": \"none\"}, "
                          "\"interaction_category\": \"other\", \"gesture\": \"none\"}"}};

  Result<LlmReply> chat(const LlmRequest& request, const std::function<void(std::string_view)>& on_text,
                        const CancelToken& cancel, std::chrono::milliseconds timeout) override {
    ScriptedReply r;
    {
      std::lock_guard lock(mutex_);
      requests.push_back(request);
      if (!replies.empty()) {
        r = replies.front();
        replies.pop_front();
      } else {
        r = fallback;
      }
    }
    if (r.wait_for_cancel) {
      const auto end = std::chrono::steady_clock::now() + timeout;
      while (!cancel.cancelled() && std::chrono::steady_clock::now() < end) std::this_thread::sleep_for(std::chrono::milliseconds(1));
      if (cancel.cancelled()) return make_error(ErrorCode::kCancelled, "cancelled");
      return make_error(ErrorCode::kTimeout, "deadline");
    }
    if (r.fails) return make_error(r.error, "scripted failure");
    LlmReply reply;
    streaming = true;
    for (const auto& c : r.chunks) {
      on_text(c);
      reply.text += c;
    }
    streaming = false;
    reply.tool_calls = r.tool_calls;
    reply.finish_reason = r.tool_calls.empty() ? "stop" : "tool_calls";
    ++completed;
    return reply;
  }

 private:
  std::mutex mutex_;
};

class FakeTools : public ToolsPort {
 public:
  std::vector<ToolDefinition> definitions = {
      {"weather", "Current weather and forecast for a place",
       R"({"type":"object","properties":{"location":{"type":"string"},"days":{"type":"integer"}},"required":["location","days"],"additionalProperties":false})"},
      {"wikipedia", "Encyclopedia summary", R"({"type":"object","properties":{"query":{"type":"string"},"lang":{"type":"string"}},"required":["query","lang"],"additionalProperties":false})"}};
  std::vector<ToolCall> invoked;
  std::map<std::string, ToolOutcome> outcomes;

  Result<std::vector<ToolDefinition>> list(std::chrono::milliseconds) override { return definitions; }
  ToolOutcome invoke(const ToolCall& call, std::chrono::milliseconds) override {
    invoked.push_back(call);
    auto it = outcomes.find(call.name);
    if (it != outcomes.end()) return it->second;
    return {"no data", "offline", {}};
  }
};

class FakeMemory : public MemoryPort {
 public:
  std::vector<Passage> knowledge;
  std::map<std::string, std::vector<Passage>> episodic;  // by user
  std::vector<std::pair<std::string, std::string>> queries;  // (user, query)
  bool fail = false;

  Result<std::vector<Passage>> retrieve(const std::string& user_id, const std::string& query, int k, MemoryKind kind,
                                        bool, std::chrono::milliseconds) override {
    std::lock_guard lock(mutex_);
    queries.emplace_back(user_id, query);
    if (fail) return make_error(ErrorCode::kUnavailable, "memory down");
    std::vector<Passage> out = kind == MemoryKind::kKnowledge ? knowledge : episodic[user_id];
    if (static_cast<int>(out.size()) > k) out.resize(static_cast<std::size_t>(k));
    return out;
  }

 private:
  std::mutex mutex_;
};

class RecordingSink : public DialogueSink {
 public:
  std::vector<ResponseSegment> segments;
  std::vector<TurnOut> turns;
  std::vector<AgentState> states;
  std::function<void(const ResponseSegment&)> on_segment_hook;

  void on_segment(const ResponseSegment& s) override {
    if (on_segment_hook) on_segment_hook(s);
    std::lock_guard lock(mutex_);
    segments.push_back(s);
  }
  void on_turn(const TurnOut& t) override {
    std::lock_guard lock(mutex_);
    turns.push_back(t);
  }
  void on_status(AgentState s, const std::string&, const std::string&) override {
    std::lock_guard lock(mutex_);
    states.push_back(s);
  }
  std::string spoken() const {
    std::string out;
    for (const auto& s : segments) out += (out.empty() ? "" : " ") + s.text;
    return out;
  }

 private:
  std::mutex mutex_;
};

inline std::string answer_json(const std::string& response, const std::string& emotion = "neutral", double intensity = 0,
                               const std::string& category = "other") {
  return "{\"response\": \"" + response + "\", \"emotion\": {\"label\": \"" + emotion + "\", \"intensity\": " +
         std::to_string(intensity) + ", \"cause\": \"none\"}, \"interaction_category\": \"" + category +
         "\", \"gesture\": \"none\"}";
}

}  // namespace nadine::agent::testing
