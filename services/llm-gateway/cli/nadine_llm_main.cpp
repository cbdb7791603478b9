// nadine-llm (run as `nadine llm ...`): talk to the LLM gateway from a terminal.
//   nadine-llm chat "TEXT" [--server ADDR] [--direct] [--system TEXT] [--model M] [--json] [--timeout-ms N]
//   nadine-llm embed "TEXT"... [--server ADDR] [--direct]
#include <grpcpp/grpcpp.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "llm.grpc.pb.h"
#include "nadine/common/log.h"
#include "nadine/llm/backend_factory.h"
#include "nadine/llm/llm_config.h"
#include "nadine/llm/llm_service_adapter.h"
#include "nadine/rpc/grpc_server.h"

namespace {

using Clock = std::chrono::steady_clock;
namespace v1 = nadine::llm::v1;

const char* kAnswerSchema =
    R"({"type":"object","additionalProperties":false,"required":["response","emotion","interaction_category","gesture"],)"
    R"("properties":{"response":{"type":"string"},"emotion":{"type":"object","additionalProperties":false,)"
    R"("required":["label","intensity","cause"],"properties":{"label":{"type":"string","enum":["happiness","sadness",)"
    R"("anger","fear","disgust","surprise","neutral"]},"intensity":{"type":"number"},"cause":{"type":"string"}}},)"
    R"("interaction_category":{"type":"string","enum":["greeting","farewell","question","request","compliment",)"
    R"("insult","small_talk","other"]},"gesture":{"type":"string"}}})";

struct ToolSpec {
  const char* name;
  const char* description;
  const char* schema;
};
// The tool-hub's four tools (tools-apis.md §1), strict form: every property required.
const ToolSpec kTools[] = {
    {"weather", "Current weather and a short forecast for a place",
     R"({"type":"object","properties":{"location":{"type":"string"},"days":{"type":"integer"}},"required":["location","days"],"additionalProperties":false})"},
    {"news", "Recent news articles on a topic; empty query = top headlines",
     R"({"type":"object","properties":{"query":{"type":"string"}},"required":["query"],"additionalProperties":false})"},
    {"web_search", "Search the web",
     R"({"type":"object","properties":{"query":{"type":"string"}},"required":["query"],"additionalProperties":false})"},
    {"wikipedia", "Summary of a Wikipedia article",
     R"({"type":"object","properties":{"query":{"type":"string"},"lang":{"type":"string"}},"required":["query","lang"],"additionalProperties":false})"},
};

void usage(std::ostream& out = std::cerr) {
  out << "usage: nadine-llm chat \"TEXT\" [--server ADDR] [--direct] [--system TEXT] [--model M] [--json]\n"
               "                       [--tools] [--timeout-ms N]\n"
               "       nadine-llm embed \"TEXT\"... [--server ADDR] [--direct]\n"
               "  --server ADDR  the llm-gateway (default 127.0.0.1:50051)\n"
               "  --direct       skip the gateway: use the backend library in this process (env as the gateway)\n"
               "  --json         ask for the structured robot answer (response_format json_schema)\n"
               "  --tools        offer the four tool definitions (weather, news, web_search, wikipedia); tool calls\n"
               "                 are printed, not executed (use `nadine tools call` for that)\n";
}

double ms_since(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

}  // namespace

int main(int argc, char** argv) {
  // --help / -h anywhere: the usage, exit 0, nothing sent.
  for (int i = 1; i < argc; ++i) {
    if (std::string(argv[i]) == "--help" || std::string(argv[i]) == "-h" || (i == 1 && std::string(argv[i]) == "help")) {
      usage(std::cout);
      return 0;
    }
  }
  if (argc < 3) {
    usage();
    return 2;
  }
  const std::string command = argv[1];
  std::vector<std::string> texts;
  std::string server = "127.0.0.1:50051", system, model;
  bool direct = false, structured = false, with_tools = false;
  int timeout_ms = 60000;
  for (int i = 2; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        usage();
        std::exit(2);
      }
      return argv[++i];
    };
    if (arg == "--server") server = value();
    else if (arg == "--direct") direct = true;
    else if (arg == "--system") system = value();
    else if (arg == "--model") model = value();
    else if (arg == "--json") structured = true;
    else if (arg == "--tools") with_tools = true;
    else if (arg == "--timeout-ms") {
      const std::string text = value();
      char* end = nullptr;
      const long parsed = std::strtol(text.c_str(), &end, 10);
      if (text.empty() || *end != '\0' || parsed <= 0 || parsed > 3600000) {
        std::fprintf(stderr, "nadine-llm: --timeout-ms: '%s' is not a number of milliseconds in [1, 3600000]\n", text.c_str());
        return 2;
      }
      timeout_ms = static_cast<int>(parsed);
    }
    else if (arg.rfind("--", 0) == 0) {
      usage();
      return 2;
    } else {
      texts.push_back(arg);
    }
  }
  if (texts.empty() || (command != "chat" && command != "embed")) {
    usage();
    return 2;
  }
  nadine::log::init("nadine-llm", "warn");

  v1::ChatRequest request;
  if (!system.empty()) {
    auto* m = request.add_messages();
    m->set_role("system");
    m->set_content(system);
  }
  auto* user = request.add_messages();
  user->set_role("user");
  user->set_content(texts.front());
  request.set_model(model);
  request.set_request_id("cli");
  if (structured) {
    request.mutable_response_format()->set_name("robot_reply");
    request.mutable_response_format()->set_json_schema(kAnswerSchema);
    request.mutable_response_format()->set_strict(true);
  }

  if (with_tools) {
    for (const auto& [name, description, schema] : kTools) {
      auto* tool = request.add_tools();
      tool->set_name(name);
      tool->set_description(description);
      tool->set_parameters_json_schema(schema);
      tool->set_strict(true);
    }
  }
  auto hint = [&](const grpc::Status& status) -> std::string {
    return status.error_code() == grpc::StatusCode::UNAVAILABLE ? " (is llm-gateway running on " + server + "?)" : "";
  };

  std::shared_ptr<nadine::llm::ChatBackend> backend;
  std::unique_ptr<v1::Llm::Stub> stub;
  if (direct) {
    nadine::llm::LlmConfig config;
    nadine::llm::apply_environment(config, nadine::llm::process_environment());
    try {
      backend = nadine::llm::make_backend(config);
    } catch (const std::exception& e) {
      std::cerr << e.what() << "\n";
      return 2;
    }
  } else {
    stub = v1::Llm::NewStub(nadine::rpc::make_channel(server));  // TLS with a keystore
  }

  if (command == "embed") {
    v1::EmbedRequest embed;
    for (const auto& t : texts) embed.add_inputs(t);
    embed.set_model(model);
    v1::EmbedResponse response;
    if (direct) {
      auto result = backend->embed({texts, model});
      if (!result) {
        std::cerr << result.error().describe() << "\n";
        return 1;
      }
      for (std::size_t i = 0; i < result->embeddings.size(); ++i) {
        std::cout << texts[i] << ": dim " << result->dimension << ", first " << result->embeddings[i].at(0) << "\n";
      }
      return 0;
    }
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::milliseconds(timeout_ms));
    const grpc::Status status = stub->Embed(&context, embed, &response);
    if (!status.ok()) {
      std::cerr << "Embed failed: " << status.error_message() << hint(status) << "\n";
      return 1;
    }
    for (int i = 0; i < response.embeddings_size(); ++i) {
      std::cout << texts[static_cast<std::size_t>(i)] << ": dim " << response.dimension() << ", first "
                << (response.embeddings(i).values_size() ? response.embeddings(i).values(0) : 0.0f) << "\n";
    }
    return 0;
  }

  const auto start = Clock::now();
  double first_ms = -1;
  auto print = [&](const v1::ChatChunk& chunk) {
    if (!chunk.text_delta().empty()) {
      if (first_ms < 0) first_ms = ms_since(start);
      std::cout << chunk.text_delta() << std::flush;
    }
    for (const auto& call : chunk.tool_calls()) {
      if (first_ms < 0) first_ms = ms_since(start);
      std::cout << "[tool call " << call.id() << "] " << call.name() << "(" << call.arguments_json() << ")\n";
    }
  };
  v1::ChatChunk last;
  if (direct) {
    nadine::llm::CancelToken cancel;
    auto result = backend->chat(nadine::llm::from_proto(request),
                                [&](const nadine::llm::ChatChunk& c) { print(nadine::llm::to_proto(c)); }, cancel);
    last = nadine::llm::final_chunk(result, backend->name(), backend->default_model());
  } else {
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::milliseconds(timeout_ms));
    auto reader = stub->Chat(&context, request);
    v1::ChatChunk chunk;
    while (reader->Read(&chunk)) {
      print(chunk);
      if (chunk.is_last()) last = chunk;
    }
    const grpc::Status status = reader->Finish();
    if (!status.ok()) {
      std::cerr << "\nChat failed: " << status.error_message() << hint(status) << "\n";
      return 1;
    }
  }
  std::cout << "\n";
  std::cerr << "-- backend " << last.backend() << ", model " << last.model() << ", finish " << last.finish_reason();
  if (last.has_usage()) std::cerr << ", tokens " << last.usage().prompt_tokens() << "/" << last.usage().completion_tokens();
  std::cerr << ", first token " << (first_ms < 0 ? 0.0 : first_ms) << " ms, total " << ms_since(start) << " ms\n";
  if (!last.error().empty()) {
    std::cerr << "error: " << last.error() << "\n";
    return 1;
  }
  return 0;
}
