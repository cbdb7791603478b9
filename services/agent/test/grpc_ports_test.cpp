// The agent's gRPC ports against in-process servers on 127.0.0.1:0.
#include <catch2/catch.hpp>

#include <thread>

#include "llm.grpc.pb.h"
#include "memory.grpc.pb.h"
#include "nadine/agent/grpc_ports.h"
#include "nadine/rpc/grpc_server.h"
#include "tools.grpc.pb.h"

using namespace nadine::agent;
using namespace std::chrono_literals;

namespace {

class StreamingLlm final : public nadine::llm::v1::Llm::Service {
 public:
  std::atomic<bool> saw_cancel{false};
  nadine::llm::v1::ChatRequest last;
  grpc::Status Chat(grpc::ServerContext* context, const nadine::llm::v1::ChatRequest* request,
                    grpc::ServerWriter<nadine::llm::v1::ChatChunk>* writer) override {
    last = *request;
    if (request->messages(0).content() == "hang") {
      while (!context->IsCancelled()) std::this_thread::sleep_for(2ms);
      saw_cancel = true;
      return grpc::Status::CANCELLED;
    }
    nadine::llm::v1::ChatChunk chunk;
    for (const char* piece : {"Hel", "lo"}) {
      chunk.set_text_delta(piece);
      writer->Write(chunk);
    }
    nadine::llm::v1::ChatChunk end;
    auto* call = end.add_tool_calls();
    call->set_id("call_9");
    call->set_name("weather");
    call->set_arguments_json(R"({"location":"Oslo","days":1})");
    end.set_finish_reason("tool_calls");
    end.set_backend("reflex");
    end.set_is_last(true);
    writer->Write(end);
    return grpc::Status::OK;
  }
};

class LeakyMemory final : public nadine::memory::v1::Memory::Service {
 public:
  grpc::Status Retrieve(grpc::ServerContext*, const nadine::memory::v1::RetrieveRequest* request,
                        nadine::memory::v1::RetrieveResponse* response) override {
    auto* mine = response->add_episodic();
    mine->set_id("m1");
    mine->set_user_id(request->user_id());
    mine->set_text("mine");
    auto* other = response->add_episodic();  // a store bug: another user's memory
    other->set_id("m2");
    other->set_user_id("u-other");
    other->set_text("theirs");
    return grpc::Status::OK;
  }
};

class OneTool final : public nadine::tools::v1::Tools::Service {
 public:
  grpc::Status List(grpc::ServerContext*, const nadine::tools::v1::ListRequest*, nadine::tools::v1::ListResponse* r) override {
    auto* t = r->add_tools();
    t->set_name("weather");
    t->set_enabled(true);
    auto* off = r->add_tools();
    off->set_name("news");
    off->set_enabled(false);
    return grpc::Status::OK;
  }
  grpc::Status Invoke(grpc::ServerContext*, const nadine::tools::v1::ToolCall* call, nadine::tools::v1::ToolResult* r) override {
    r->set_content("Oslo: 3 °C");
    r->set_call_id(call->call_id());
    return grpc::Status::OK;
  }
};

}  // namespace

TEST_CASE("the LLM port streams text and assembles tool calls over gRPC") {
  StreamingLlm service;
  auto server = nadine::rpc::GrpcServer::start({}, {&service}).value();
  auto llm = make_grpc_llm(server->address());
  LlmRequest request;
  request.messages = {{"system", "be brief", {}, ""}, {"user", "hi", {}, ""}};
  request.tools = {{"weather", "w", "{}"}};
  request.response_schema_json = "{}";
  std::string streamed;
  CancelToken cancel;
  auto reply = llm->chat(request, [&](std::string_view d) { streamed += d; }, cancel, 5s);
  REQUIRE(reply.ok());
  CHECK(streamed == "Hello");
  CHECK(reply->text == "Hello");
  REQUIRE(reply->tool_calls.size() == 1);
  CHECK(reply->tool_calls[0].arguments_json == R"({"location":"Oslo","days":1})");
  CHECK(reply->backend == "reflex");
  CHECK(service.last.tools(0).name() == "weather");
  CHECK(service.last.response_format().json_schema() == "{}");
}

TEST_CASE("cancelling the LLM port cancels the server's call") {
  StreamingLlm service;
  auto server = nadine::rpc::GrpcServer::start({}, {&service}).value();
  auto llm = make_grpc_llm(server->address());
  LlmRequest request;
  request.messages = {{"user", "hang", {}, ""}};
  CancelToken cancel;
  std::thread canceller([&] {
    std::this_thread::sleep_for(50ms);
    cancel.cancel();
  });
  auto reply = llm->chat(request, [](std::string_view) {}, cancel, 10s);
  canceller.join();
  REQUIRE_FALSE(reply.ok());
  CHECK(reply.error().code == nadine::ErrorCode::kCancelled);
  for (int i = 0; i < 500 && !service.saw_cancel; ++i) std::this_thread::sleep_for(2ms);
  CHECK(service.saw_cancel);
}

TEST_CASE("an unreachable LLM is an error, not a hang") {
  auto llm = make_grpc_llm("127.0.0.1:1");
  CancelToken cancel;
  auto reply = llm->chat({}, [](std::string_view) {}, cancel, 300ms);
  CHECK_FALSE(reply.ok());
}

TEST_CASE("the memory port drops episodic results of other users") {
  LeakyMemory service;
  auto server = nadine::rpc::GrpcServer::start({}, {&service}).value();
  auto memory = make_grpc_memory(server->address());
  auto got = memory->retrieve("u-me", "anything", 5, MemoryKind::kEpisodic, false, 2s);
  REQUIRE(got.ok());
  REQUIRE(got->size() == 1);
  CHECK(got->front().text == "mine");
}

TEST_CASE("the tools port lists enabled tools and invokes them") {
  OneTool service;
  auto server = nadine::rpc::GrpcServer::start({}, {&service}).value();
  auto tools = make_grpc_tools(server->address());
  auto listed = tools->list(2s);
  REQUIRE(listed.ok());
  REQUIRE(listed->size() == 1);
  CHECK(tools->invoke({"c1", "weather", "{}"}, 2s).content == "Oslo: 3 °C");
  auto dead = make_grpc_tools("127.0.0.1:1");
  CHECK(dead->invoke({"c2", "weather", "{}"}, 200ms).error == "unavailable");
}
