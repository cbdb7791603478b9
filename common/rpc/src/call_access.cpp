#include "nadine/rpc/call_access.h"

#include <algorithm>

namespace nadine::rpc {

const std::vector<CallGrant>& call_grants() {
  // Memory holds what the robot knows of each visitor: only the agent reads and writes turns,
  // only the memory tool (`nadine memory`) lists, ingests and forgets.
  static const std::vector<CallGrant> grants = {
      {"/nadine.memory.v1.Memory/Retrieve", {"agent", "nadine-memory"}},
      {"/nadine.memory.v1.Memory/AppendTurns", {"agent"}},
      {"/nadine.memory.v1.Memory/ListMemories", {"nadine-memory"}},
      {"/nadine.memory.v1.Memory/ForgetUser", {"nadine-memory"}},
      {"/nadine.memory.v1.Memory/IngestKnowledge", {"nadine-memory"}},
  };
  return grants;
}

bool call_allowed(std::string_view method, std::string_view identity) {
  if (identity == "operator") return true;
  for (const CallGrant& grant : call_grants()) {
    if (grant.method != method) continue;
    return std::find(grant.identities.begin(), grant.identities.end(), identity) != grant.identities.end();
  }
  return true;
}

grpc::Status authorize_call(const grpc::ServerContext& context, std::string_view method) {
  const std::shared_ptr<const grpc::AuthContext> auth = context.auth_context();
  // Plaintext (no keystore, loopback only): nobody to name.
  if (!auth || !auth->IsPeerAuthenticated()) return grpc::Status::OK;
  const std::vector<grpc::string_ref> names = auth->FindPropertyValues("x509_common_name");
  const std::string identity = names.empty() ? std::string() : std::string(names.front().data(), names.front().size());
  if (call_allowed(method, identity)) return grpc::Status::OK;
  std::string allowed = "operator";
  for (const CallGrant& grant : call_grants()) {
    if (grant.method != method) continue;
    for (std::string_view id : grant.identities) allowed += ", " + std::string(id);
  }
  return {grpc::StatusCode::PERMISSION_DENIED,
          "identity '" + identity + "' may not call " + std::string(method) + " (allowed: " + allowed + ")"};
}

}  // namespace nadine::rpc
