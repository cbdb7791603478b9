#include "nadine/memory/memory_grpc_service.h"

#include "nadine/rpc/call_access.h"
#include "nadine/rpc/request_checks.h"
#include "nadine/rpc/status_map.h"

#include <chrono>

namespace nadine::memory {
namespace {

void fill_passage(const Passage& p, v1::Passage* out) {
  out->set_id(std::to_string(p.memory_id));
  out->set_kind(p.kind == MemoryKind::kKnowledge ? v1::KNOWLEDGE : v1::EPISODIC);
  out->set_text(p.text);
  out->set_score(p.score);
  out->set_source(p.source);
  out->set_user_id(p.user_id);
  out->set_start_time_ns(p.first_stamp_ns);
  out->set_end_time_ns(p.last_stamp_ns);
  for (const auto& id : p.turn_ids) out->add_turn_ids(id);
}

}  // namespace


grpc::Status MemoryGrpcService::Retrieve(grpc::ServerContext* context, const v1::RetrieveRequest* request,
                                         v1::RetrieveResponse* response) {
  if (auto denied = rpc::authorize_call(*context, "/nadine.memory.v1.Memory/Retrieve"); !denied.ok()) return denied;
  const auto start = std::chrono::steady_clock::now();
  if (request->k() < 0 || request->k() > 100) return {grpc::StatusCode::INVALID_ARGUMENT, "k must be in [0, 100]"};
  if (auto s = rpc::check_user_id(request->user_id(), "user_id"); !s.ok()) return s;
  RetrieveRequest req;
  req.user_id = request->user_id();
  req.query = request->query();
  req.k = request->k();
  req.recency_rerank = request->recency_rerank();
  if (request->kinds_size() > 0) {
    req.knowledge = req.episodic = false;
    for (int kind : request->kinds()) {
      if (kind == v1::KNOWLEDGE) req.knowledge = true;
      else if (kind == v1::EPISODIC) req.episodic = true;
      else req.knowledge = req.episodic = true;
    }
    if (req.episodic && !req.knowledge && req.user_id.empty())
      return {grpc::StatusCode::INVALID_ARGUMENT, "episodic retrieval needs a user_id"};
  }
  auto result = store_.retrieve(req);
  if (!result) return rpc::to_grpc_status(result.error());
  for (const auto& p : result->knowledge) fill_passage(p, response->add_knowledge());
  for (const auto& p : result->episodic) fill_passage(p, response->add_episodic());
  response->set_elapsed_ms(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
  return grpc::Status::OK;
}

grpc::Status MemoryGrpcService::IngestKnowledge(grpc::ServerContext* context, grpc::ServerReader<v1::Document>* reader,
                                                v1::IngestResponse* response) {
  if (auto denied = rpc::authorize_call(*context, "/nadine.memory.v1.Memory/IngestKnowledge"); !denied.ok()) return denied;
  v1::Document doc;
  int documents = 0, chunks = 0;
  while (reader->Read(&doc)) {
    auto r = store_.ingest_document({doc.name(), doc.text(), doc.mime_type().empty() ? "text/plain" : doc.mime_type()});
    if (!r) return rpc::to_grpc_status(r.error());
    documents += r->documents + r->unchanged;
    chunks += r->chunks;
  }
  response->set_documents(documents);
  response->set_chunks(chunks);
  return grpc::Status::OK;
}

grpc::Status MemoryGrpcService::AppendTurns(grpc::ServerContext* context, const v1::AppendTurnsRequest* request,
                                            v1::AppendTurnsResponse* response) {
  if (auto denied = rpc::authorize_call(*context, "/nadine.memory.v1.Memory/AppendTurns"); !denied.ok()) return denied;
  std::vector<TurnInput> turns;
  turns.reserve(request->turns_size());
  for (const auto& t : request->turns()) {
    const std::string field = "turns[" + std::to_string(turns.size()) + "].user_id";
    if (auto s = rpc::check_user_id(t.user_id(), field); !s.ok()) return s;
    TurnInput in;
    in.turn_id = t.turn_id();
    in.user_id = t.user_id();
    in.session_id = t.session_id();
    in.role = t.role();
    in.text = t.text();
    in.stamp_ns = t.stamp_ns();
    in.session_end = t.session_end();
    turns.push_back(std::move(in));
  }
  auto r = store_.append_turns(turns);
  if (!r) return rpc::to_grpc_status(r.error());
  response->set_accepted(r->accepted);
  response->set_duplicates(r->duplicates);
  response->set_segments_created(r->segments_created);
  return grpc::Status::OK;
}

grpc::Status MemoryGrpcService::ListMemories(grpc::ServerContext* context, const v1::ListMemoriesRequest* request,
                                             v1::ListMemoriesResponse* response) {
  if (auto denied = rpc::authorize_call(*context, "/nadine.memory.v1.Memory/ListMemories"); !denied.ok()) return denied;
  if (request->user_id().empty()) return {grpc::StatusCode::INVALID_ARGUMENT, "user_id is required"};
  if (auto s = rpc::check_user_id(request->user_id(), "user_id"); !s.ok()) return s;
  if (request->limit() < 0 || request->offset() < 0)
    return {grpc::StatusCode::INVALID_ARGUMENT, "limit and offset must not be negative"};
  auto r = store_.list_memories(request->user_id(), request->limit() == 0 ? 100 : request->limit(), request->offset());
  if (!r) return rpc::to_grpc_status(r.error());
  for (const auto& s : r->segments) {
    auto* out = response->add_segments();
    out->set_id(std::to_string(s.memory_id));
    out->set_user_id(s.user_id);
    out->set_session_id(s.session_id);
    out->set_text(s.text);
    out->set_start_time_ns(s.first_stamp_ns);
    out->set_end_time_ns(s.last_stamp_ns);
    for (const auto& id : s.turn_ids) out->add_turn_ids(id);
  }
  response->set_total(r->total);
  return grpc::Status::OK;
}

grpc::Status MemoryGrpcService::ForgetUser(grpc::ServerContext* context, const v1::ForgetUserRequest* request,
                                           v1::ForgetUserResponse* response) {
  if (auto denied = rpc::authorize_call(*context, "/nadine.memory.v1.Memory/ForgetUser"); !denied.ok()) return denied;
  if (request->user_id().empty()) return {grpc::StatusCode::INVALID_ARGUMENT, "user_id is required"};
  if (auto s = rpc::check_user_id(request->user_id(), "user_id"); !s.ok()) return s;
  auto r = store_.forget_user(request->user_id());
  if (!r) return rpc::to_grpc_status(r.error());
  response->set_turns_deleted(r->turns_deleted);
  response->set_segments_deleted(r->segments_deleted);
  return grpc::Status::OK;
}

grpc::Status MemoryGrpcService::Stats(grpc::ServerContext*, const v1::StatsRequest*, v1::StatsResponse* response) {
  auto s = store_.stats();
  if (!s) return rpc::to_grpc_status(s.error());
  response->set_users(s->users);
  response->set_sessions(s->sessions);
  response->set_turns(s->turns);
  response->set_segments(s->segments);
  response->set_knowledge_chunks(s->knowledge_chunks);
  response->set_documents(s->documents);
  response->set_embedder(s->embedder);
  response->set_dimension(s->dimension);
  response->set_database_bytes(s->database_bytes);
  return grpc::Status::OK;
}

}  // namespace nadine::memory
