#include "nadine/rpc/request_checks.h"

#include <string>

#include "nadine/common/user_id.h"

namespace nadine::rpc {

grpc::Status check_user_id(std::string_view id, std::string_view field) {
  if (fits_user_id(id)) return grpc::Status::OK;
  return {grpc::StatusCode::INVALID_ARGUMENT, std::string(field) + ": user ids are at most " +
                                                  std::to_string(kMaxUserIdBytes) + " bytes (got " +
                                                  std::to_string(id.size()) + ")"};
}

grpc::Status check_length(std::string_view value, std::size_t max_bytes, std::string_view field) {
  if (value.size() <= max_bytes) return grpc::Status::OK;
  return {grpc::StatusCode::INVALID_ARGUMENT, std::string(field) + ": at most " + std::to_string(max_bytes) +
                                                  " bytes (got " + std::to_string(value.size()) + ")"};
}

}  // namespace nadine::rpc
