// The handlers' request checks: a 64-byte user id passes, a 65-byte one is refused naming the field.
#include "nadine/rpc/request_checks.h"

#include <catch2/catch.hpp>
#include <string>

using namespace nadine::rpc;

TEST_CASE("user ids up to 64 bytes pass, longer ones are refused with the field's name") {
  CHECK(check_user_id("", "user_id").ok());
  CHECK(check_user_id("u-42", "user_id").ok());
  CHECK(check_user_id("urn:uuid:0f8fad5b-d9cb-469f-a165-70867728950e", "user_id").ok());
  CHECK(check_user_id(std::string(64, 'a'), "user_id").ok());
  const grpc::Status refused = check_user_id(std::string(65, 'a'), "turns[3].user_id");
  CHECK(refused.error_code() == grpc::StatusCode::INVALID_ARGUMENT);
  CHECK(refused.error_message() == "turns[3].user_id: user ids are at most 64 bytes (got 65)");
}

TEST_CASE("a length bound refuses one byte more, with the field and both sizes") {
  CHECK(check_length(std::string(10, 'x'), 10, "query").ok());
  const grpc::Status refused = check_length(std::string(11, 'x'), 10, "query");
  CHECK(refused.error_code() == grpc::StatusCode::INVALID_ARGUMENT);
  CHECK(refused.error_message() == "query: at most 10 bytes (got 11)");
}
