#include <catch2/catch.hpp>

#include "nadine/rpc/call_access.h"

using nadine::rpc::call_allowed;

TEST_CASE("memory's personal methods answer only their identities; operator may call all") {
  CHECK(call_allowed("/nadine.memory.v1.Memory/Retrieve", "agent"));
  CHECK(call_allowed("/nadine.memory.v1.Memory/Retrieve", "nadine-memory"));
  CHECK_FALSE(call_allowed("/nadine.memory.v1.Memory/Retrieve", "dashboard"));
  CHECK(call_allowed("/nadine.memory.v1.Memory/ForgetUser", "nadine-memory"));
  CHECK_FALSE(call_allowed("/nadine.memory.v1.Memory/ForgetUser", "agent"));
  CHECK_FALSE(call_allowed("/nadine.memory.v1.Memory/ForgetUser", ""));
  CHECK_FALSE(call_allowed("/nadine.memory.v1.Memory/AppendTurns", "nadine-memory"));
  for (const auto& grant : nadine::rpc::call_grants()) CHECK(call_allowed(grant.method, "operator"));
}

TEST_CASE("methods not in the table answer every identity of the robot's CA") {
  CHECK(call_allowed("/nadine.memory.v1.Memory/Stats", "dashboard"));
  CHECK(call_allowed("/nadine.tools.v1.Tools/Invoke", "agent"));
}
