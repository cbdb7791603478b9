#pragma once
// The checks a gRPC handler runs on a request before using it (docs/architecture.md, "Text at the
// boundaries"): identifiers and lengths are refused with INVALID_ARGUMENT naming the field, never
// cut. Each returns OK when the field passes, so a handler reads
//   if (auto s = rpc::check_user_id(request->user_id(), "user_id"); !s.ok()) return s;
// (Invalid UTF-8 in a proto3 string never reaches a handler: protobuf refuses to parse it.)
#include <grpcpp/grpcpp.h>

#include <cstddef>
#include <string_view>

namespace nadine::rpc {

// A user id that fits every contract (nadine::kMaxUserIdBytes); empty passes (the caller decides
// whether the field is required).
grpc::Status check_user_id(std::string_view id, std::string_view field);
// A field of at most `max_bytes` bytes.
grpc::Status check_length(std::string_view value, std::size_t max_bytes, std::string_view field);

}  // namespace nadine::rpc
