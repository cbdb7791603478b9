// nadine bench agent: the agent's own overhead from a final utterance to its first response
// segment, with a zero-latency scripted LLM (in process, streams its answer at once) and the real
// memory store (SQLite + hnswlib + FTS5, served over gRPC on 127.0.0.1 as in the robot).
//
//   nadine bench agent [--turns N] [--memories M]
//
// Goal (issue 6): under 20 ms p50.
#include <CLI/CLI.hpp>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "nadine/agent/dialogue_manager.h"
#include "nadine/agent/grpc_ports.h"
#include "nadine/memory/memory_grpc_service.h"
#include "nadine/memory/memory_store.h"
#include "nadine/rpc/grpc_server.h"

using namespace nadine;
using namespace nadine::agent;

namespace {

// A scripted model: waits `first_token` before answering (0: instantly), like a real one.
class ScriptedLlm final : public LlmPort {
 public:
  explicit ScriptedLlm(std::chrono::milliseconds first_token) : first_token_(first_token) {}
  Result<LlmReply> chat(const LlmRequest& request, const std::function<void(std::string_view)>& on_text,
                        const CancelToken&, std::chrono::milliseconds) override {
    if (first_token_.count() > 0) std::this_thread::sleep_for(first_token_);
    LlmReply r;
    if (request.messages.front().content.rfind("Given a chat history", 0) == 0) {
      r.text = request.messages.back().content;  // the rewrite: the question as it is
      return r;
    }
    for (const char* piece : {"{\"response\": \"That is a good question. ", "Let me tell you what I know.\", ",
                              "\"emotion\": {\"label\": \"happiness\", \"intensity\": 0.3, \"cause\": \"none\"}, ",
                              "\"interaction_category\": \"question\", \"gesture\": \"nod\"}"}) {
      on_text(piece);
      r.text += piece;
    }
    return r;
  }

 private:
  std::chrono::milliseconds first_token_;
};

class NoTools final : public ToolsPort {
 public:
  Result<std::vector<ToolDefinition>> list(std::chrono::milliseconds) override {
    return std::vector<ToolDefinition>{{"weather", "weather", "{}"}, {"wikipedia", "wiki", "{}"}};
  }
  ToolOutcome invoke(const ToolCall&, std::chrono::milliseconds) override { return {"offline", "offline", {}}; }
};

class FirstSegmentClock final : public DialogueSink {
 public:
  std::atomic<Nanos> first{0};
  void on_segment(const ResponseSegment&) override {
    Nanos expected = 0;
    first.compare_exchange_strong(expected, SystemClock::instance().now());
  }
  void on_turn(const TurnOut&) override {}
  void on_status(AgentState, const std::string&, const std::string&) override {}
};

double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[static_cast<std::size_t>(p * static_cast<double>(v.size() - 1))];
}

}  // namespace

int main(int argc, char** argv) {
  int turns = 300, memories = 200, llm_ms = 0;
  std::string contextualise = "auto";
  bool refer_back = false;
  CLI::App app("the agent's turn loop with an in-process memory store and a scripted LLM", "nadine bench agent");
  app.add_option("--turns", turns, "turns to run")->capture_default_str()->check(CLI::Range(1, 1000000));
  app.add_option("--memories", memories, "memories stored first")->capture_default_str()->check(CLI::Range(0, 10000000));
  app.add_option("--llm-ms", llm_ms, "scripted LLM latency")->capture_default_str()->check(CLI::Range(0, 600000));
  app.add_option("--contextualise", contextualise, "query rewriting")
      ->capture_default_str()
      ->check(CLI::IsMember({"always", "auto", "never"}));
  app.add_flag("--refer-back", refer_back, "turns that refer back to earlier ones");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  const auto dir = std::filesystem::temp_directory_path() / ("nadine-bench-agent-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  memory::MemoryConfig mc;
  mc.data_dir = dir.string();
  auto store = memory::MemoryStore::open(mc);
  if (!store) {
    std::fprintf(stderr, "memory store: %s\n", store.error().message.c_str());
    return 1;
  }
  // A knowledge base and a user with a history of visits.
  for (int d = 0; d < 20; ++d) {
    std::string text;
    for (int p = 0; p < 10; ++p)
      text += "Section " + std::to_string(p) + " of document " + std::to_string(d) +
              ": breakfast is served in the garden room, the pool opens at seven, the museum tour starts at ten. ";
    (void)(*store)->ingest_document({"doc" + std::to_string(d) + ".md", text, "text/plain"});
  }
  std::vector<memory::TurnInput> history;
  for (int i = 0; i < memories * 2; ++i) {
    history.push_back({"hist-" + std::to_string(i), "u-1", "s-old-" + std::to_string(i / 20), i % 2 ? "assistant" : "user",
                       (i % 2 ? "I remember that. " : "I told you about my garden and my cat number ") + std::to_string(i),
                       1700000000000000000LL + i * 1000000000LL, "", false});
  }
  (void)(*store)->append_turns(history);
  memory::MemoryGrpcService service(**store);
  auto server = rpc::GrpcServer::start({}, {&service});
  if (!server) {
    std::fprintf(stderr, "%s\n", server.error().message.c_str());
    return 1;
  }
  auto memory_port = make_grpc_memory((*server)->address());
  ScriptedLlm llm{std::chrono::milliseconds(llm_ms)};
  NoTools tools;
  FirstSegmentClock sink;
  AgentConfig config;
  config.contextualise = contextualise;
  DialogueManager agent(config, llm, tools, *memory_port, sink, SystemClock::instance());
  std::vector<double> first_segment_ms, retrieve_ms;
  const char* questions[] = {"When is breakfast served?", "What did I tell you about my garden?", "When does the pool open?",
                             "Tell me about the museum tour", "Do you remember my cat?"};
  if (refer_back) {  // two in five refer back to the conversation, so `auto` rewrites them
    questions[2] = "And when does it open?";
    questions[4] = "Is it far from here?";
  }
  for (int i = 0; i < turns + 20; ++i) {
    sink.first = 0;
    const Nanos t0 = SystemClock::instance().now();
    CancelToken cancel;
    agent.handle_utterance({"utt-" + std::to_string(i), "u-1", questions[i % 5], 1.0, true}, cancel);
    if (i < 20) continue;  // warm-up: connections, caches
    first_segment_ms.push_back(to_millis(sink.first.load() - t0));
  }
  std::printf("# agent overhead: utterance -> first response segment, %d turns, zero-latency LLM, real memory store\n", turns);
  std::printf("# (contextualise call + parallel Retrieve of knowledge and episodic + prompt + streaming parse)\n");
  std::printf("# model: %d ms to first token; contextualise %s%s\n", llm_ms, contextualise.c_str(),
              refer_back ? "; 2 of 5 utterances refer back" : "");
  std::printf("first segment: p50 %.2f ms, p99 %.2f ms, max %.2f ms\n", percentile(first_segment_ms, 0.5),
              percentile(first_segment_ms, 0.99), percentile(first_segment_ms, 1.0));
  std::filesystem::remove_all(dir);
  return 0;
}
