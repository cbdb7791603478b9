#include <catch2/catch.hpp>

#include "nadine/common/log.h"

TEST_CASE("registered secrets are masked") {
  nadine::log::register_secret("sk-test-123456");
  CHECK(nadine::log::mask_secrets("Authorization: Bearer sk-test-123456") == "Authorization: Bearer ***");
  CHECK(nadine::log::mask_secrets("nothing here") == "nothing here");
}

TEST_CASE("log levels parse and reject unknown names") {
  CHECK(nadine::log::parse_level("warn") == nadine::log::Level::kWarn);
  CHECK_THROWS_WITH(nadine::log::parse_level("loud"), Catch::Contains("loud"));
}
