#include "nadine/llm/llm_service_adapter.h"

#include <grpcpp/grpcpp.h>

#include <chrono>

#include "nadine/common/log.h"
#include "nadine/rpc/request_checks.h"
#include "nadine/rpc/status_map.h"

namespace nadine::llm {

ChatRequest from_proto(const v1::ChatRequest& in) {
  ChatRequest out;
  out.messages.reserve(static_cast<std::size_t>(in.messages_size()));
  for (const auto& m : in.messages()) {
    ChatMessage message;
    message.role = m.role();
    message.content = m.content();
    message.tool_call_id = m.tool_call_id();
    message.name = m.name();
    for (const auto& call : m.tool_calls()) message.tool_calls.push_back({call.id(), call.name(), call.arguments_json()});
    out.messages.push_back(std::move(message));
  }
  for (const auto& tool : in.tools()) {
    out.tools.push_back({tool.name(), tool.description(), tool.parameters_json_schema(), tool.strict()});
  }
  out.tool_choice = in.tool_choice();
  out.response_format = {in.response_format().name(), in.response_format().json_schema(), in.response_format().strict()};
  const auto& s = in.sampling();
  if (s.has_temperature()) out.sampling.temperature = s.temperature();
  if (s.has_top_p()) out.sampling.top_p = s.top_p();
  if (s.has_max_tokens()) out.sampling.max_tokens = s.max_tokens();
  if (s.has_seed()) out.sampling.seed = s.seed();
  for (const auto& stop : s.stop()) out.sampling.stop.push_back(stop);
  out.model = in.model();
  out.request_id = in.request_id();
  if (in.has_context()) out.context = from_proto(in.context());
  return out;
}

ChatContext from_proto(const v1::ChatContext& in) {
  ChatContext out;
  out.present = true;
  out.persona = {in.persona().robot_name(), in.persona().role(), in.persona().personality(), in.persona().built_by()};
  for (const auto& k : in.knowledge()) out.knowledge.push_back({k.source(), k.text(), k.score()});
  for (const auto& m : in.memories()) {
    MemoryPassage memory;
    memory.text = m.text();
    for (const auto& line : m.lines()) memory.lines.push_back({line.speaker(), line.by_user(), line.text()});
    memory.start_time_ns = m.start_time_ns();
    memory.end_time_ns = m.end_time_ns();
    memory.session_id = m.session_id();
    memory.score = m.score();
    out.memories.push_back(std::move(memory));
  }
  const auto& u = in.user();
  out.user = {u.user_id(), u.name(), u.returning(), u.visible_emotion(), u.visible_emotion_confidence(), u.local_time()};
  const auto& a = in.affect();
  out.affect = {a.known(), a.emotion().empty() ? "neutral" : a.emotion(), a.intensity(), a.mood_octant(), a.mood_strength()};
  for (const auto& t : in.tools()) out.tools.push_back(t);
  out.answer_schema_json = in.answer_schema_json();
  out.retrieval_query = in.retrieval_query();
  return out;
}

v1::ChatChunk to_proto(const ChatChunk& chunk) {
  v1::ChatChunk out;
  out.set_text_delta(chunk.text_delta);
  for (const auto& call : chunk.tool_calls) {
    auto* c = out.add_tool_calls();
    c->set_id(call.id);
    c->set_name(call.name);
    c->set_arguments_json(call.arguments_json);
  }
  out.set_backend(chunk.backend);
  out.set_model(chunk.model);
  return out;
}

v1::ChatChunk final_chunk(const Result<ChatResult>& result, const std::string& backend, const std::string& model) {
  v1::ChatChunk out;
  out.set_is_last(true);
  if (!result.ok()) {
    out.set_finish_reason(result.error().code == ErrorCode::kCancelled ? "cancelled" : "error");
    out.set_error(result.error().describe());
    out.set_backend(backend);
    out.set_model(model);
    return out;
  }
  const ChatResult& r = result.value();
  out.set_finish_reason(r.finish_reason);
  out.set_backend(r.backend);
  out.set_model(r.model);
  if (r.usage.reported) {
    out.mutable_usage()->set_prompt_tokens(r.usage.prompt_tokens);
    out.mutable_usage()->set_completion_tokens(r.usage.completion_tokens);
    out.mutable_usage()->set_total_tokens(r.usage.total_tokens);
  }
  return out;
}

LlmServiceAdapter::LlmServiceAdapter(std::shared_ptr<ChatBackend> backend) : backend_(std::move(backend)) {}

grpc::Status LlmServiceAdapter::Chat(grpc::ServerContext* context, const v1::ChatRequest* request,
                                     grpc::ServerWriter<v1::ChatChunk>* writer) {
  if (auto s = rpc::check_user_id(request->context().user().user_id(), "context.user.user_id"); !s.ok()) return s;
  const ChatRequest chat = from_proto(*request);
  if (chat.messages.empty()) return {grpc::StatusCode::INVALID_ARGUMENT, "a chat request needs at least one message"};
  // The backend polls the token; the probe folds in the client going away or its deadline.
  CancelToken cancel([context] { return context->IsCancelled(); });
  std::string backend_name = backend_->name(), model = chat.model.empty() ? backend_->default_model() : chat.model;
  auto result = backend_->chat(
      chat,
      [&](const ChatChunk& chunk) {
        if (!chunk.backend.empty()) backend_name = chunk.backend;
        if (!chunk.model.empty()) model = chunk.model;
        if (cancel.cancelled()) return;
        if (!writer->Write(to_proto(chunk))) cancel.cancel();  // the client is gone
      },
      cancel);
  if (!result.ok()) {
    const ErrorCode code = result.error().code;
    if (code == ErrorCode::kCancelled || context->IsCancelled()) {
      return {grpc::StatusCode::CANCELLED, "cancelled: " + result.error().message};
    }
    if (code == ErrorCode::kInvalidArgument) return {grpc::StatusCode::INVALID_ARGUMENT, result.error().message};
    log::warn("llm Chat {} failed: {}", chat.request_id, result.error().describe());
  }
  writer->Write(final_chunk(result, backend_name, model));
  return grpc::Status::OK;
}

grpc::Status LlmServiceAdapter::Embed(grpc::ServerContext*, const v1::EmbedRequest* request, v1::EmbedResponse* response) {
  EmbedRequest embed;
  embed.inputs.assign(request->inputs().begin(), request->inputs().end());
  embed.model = request->model();
  if (embed.inputs.empty()) return {grpc::StatusCode::INVALID_ARGUMENT, "no inputs to embed"};
  auto result = backend_->embed(embed);
  if (!result.ok()) return {rpc::to_grpc_code(result.error().code), result.error().describe()};
  for (const auto& vector : result->embeddings) {
    auto* out = response->add_embeddings();
    out->mutable_values()->Assign(vector.begin(), vector.end());
  }
  response->set_model(result->model);
  response->set_dimension(result->dimension);
  return grpc::Status::OK;
}

void LlmServer::shutdown() {
  if (server) server->shutdown(std::chrono::milliseconds(2000));
}

Result<LlmServer> start_llm_server(const std::string& address, std::shared_ptr<ChatBackend> backend) {
  LlmServer running;
  running.service = std::make_unique<LlmServiceAdapter>(std::move(backend));
  rpc::ServerOptions options;
  options.listen = address;
  options.listen_key = "llm.listen";
  auto server = rpc::GrpcServer::start(options, {running.service.get()});
  if (!server) return server.error();
  running.server = std::move(server.value());
  running.port = running.server->port();
  return running;
}

}  // namespace nadine::llm
