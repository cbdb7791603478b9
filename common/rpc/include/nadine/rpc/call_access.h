#pragma once
// Least privilege for gRPC, as the topic table's permissions are for DDS: with a keystore, a
// client's certificate says who it is (its common name is its identity), and the methods that
// read or erase what the robot remembers of people answer only the identities listed here.
// Methods not listed answer every identity of the robot's CA. `operator` (made by
// `nadine security init`) may call everything. Without a keystore (plaintext, loopback only)
// there is no identity to check and every call is allowed.
#include <grpcpp/grpcpp.h>

#include <string>
#include <string_view>
#include <vector>

namespace nadine::rpc {

struct CallGrant {
  std::string_view method;                  // the full gRPC method: "/nadine.memory.v1.Memory/ForgetUser"
  std::vector<std::string_view> identities;  // besides `operator`
};

// The table: the single source (tools/security/README.md and docs/architecture.md name it).
const std::vector<CallGrant>& call_grants();

// True when `identity` may call `method` (full name, as in CallGrant).
bool call_allowed(std::string_view method, std::string_view identity);

// OK, or PERMISSION_DENIED naming the caller and who may call. `method` as in CallGrant.
grpc::Status authorize_call(const grpc::ServerContext& context, std::string_view method);

}  // namespace nadine::rpc
