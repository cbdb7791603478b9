// nadine.tools.v1.Tools in-process on 127.0.0.1:0: List, Invoke, and no exception across gRPC.
#include "nadine/tool_hub/tool_hub_adapter.h"
#include "replay_env.h"

#include <catch2/catch.hpp>
#include <grpcpp/grpcpp.h>
#include <nlohmann/json.hpp>

using namespace nadine::tool_hub;
using namespace nadine::tool_hub::test;

namespace {

struct ServiceEnv {
  ReplayEnv env;
  RunningToolsServer running;
  std::unique_ptr<v1::Tools::Stub> stub;

  explicit ServiceEnv(bool online) {
    if (!online) env.config = ToolsConfig{};
    ToolHub& hub = env.build();
    auto started = start_tools_server(hub, "127.0.0.1:0");
    REQUIRE(started);
    running = std::move(started.value());
    REQUIRE(running.port > 0);
    stub = v1::Tools::NewStub(
        grpc::CreateChannel("127.0.0.1:" + std::to_string(running.port), grpc::InsecureChannelCredentials()));
  }
  ~ServiceEnv() { running.server->shutdown(); }

  v1::ToolResult invoke(const std::string& name, const std::string& args, grpc::Status* status_out = nullptr) {
    grpc::ClientContext context;
    context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(20));
    v1::ToolCall call;
    call.set_name(name);
    call.set_arguments_json(args);
    call.set_call_id("call_42");
    v1::ToolResult result;
    const grpc::Status status = stub->Invoke(&context, call, &result);
    if (status_out) *status_out = status;
    return result;
  }
};

}  // namespace

TEST_CASE("gRPC List returns the four strict-compatible tool definitions") {
  ServiceEnv s(false);
  grpc::ClientContext context;
  v1::ListResponse list;
  REQUIRE(s.stub->List(&context, v1::ListRequest{}, &list).ok());
  REQUIRE(list.tools_size() == 4);
  std::vector<std::string> names;
  for (const auto& t : list.tools()) {
    names.push_back(t.name());
    CHECK_FALSE(t.enabled());
    CHECK_FALSE(t.description().empty());
    const auto schema = nlohmann::json::parse(t.parameters_json_schema());
    CHECK(schema.at("type") == "object");
    CHECK(schema.at("additionalProperties") == false);
    // strict mode: every property is required
    std::set<std::string> properties, required;
    for (auto it = schema.at("properties").begin(); it != schema.at("properties").end(); ++it) properties.insert(it.key());
    for (const auto& r : schema.at("required")) required.insert(r.get<std::string>());
    CHECK(properties == required);
  }
  CHECK(names == std::vector<std::string>{"weather", "wikipedia", "web_search", "news"});
}

TEST_CASE("gRPC Invoke answers offline with the call id when no backend is enabled") {
  ServiceEnv s(false);
  grpc::Status status;
  const v1::ToolResult r = s.invoke("weather", R"({"location":"Geneva","days":1})", &status);
  REQUIRE(status.ok());
  CHECK(r.call_id() == "call_42");
  CHECK(r.error() == "offline");
  CHECK(r.content() == "The weather service is not reachable right now.");
}

TEST_CASE("gRPC Invoke runs a tool against the replay server and carries content and sources") {
  ServiceEnv s(true);
  s.env.route("geocoding-api.open-meteo.com", "/v1/search", {{"name", "Enschede"}},
              fixture_path("openmeteo_geocoding_enschede.json"));
  s.env.route("api.open-meteo.com", "/v1/forecast", {}, fixture_path("openmeteo_forecast_berlin_daily_4d.json"));
  grpc::Status status;
  const v1::ToolResult r = s.invoke("weather", R"({"location":"Enschede","days":2})", &status);
  REQUIRE(status.ok());
  CHECK(r.error().empty());
  CHECK(framed_body(r.content(), "weather").find("Tue 15 Apr: overcast, 13 to 21 °C") != std::string::npos);
  REQUIRE(r.sources_size() == 1);
  CHECK(r.sources(0).provider() == "Open-Meteo");
  CHECK_FALSE(r.cached());
}

TEST_CASE("gRPC Invoke with garbage arguments or an unknown tool is a clean error, status OK") {
  ServiceEnv s(true);
  grpc::Status status;
  CHECK(s.invoke("weather", "{\"location\":", &status).error() == "bad_arguments");
  CHECK(status.ok());
  CHECK(s.invoke("", "", &status).error() == "bad_arguments");
  CHECK(status.ok());
  // Invalid UTF-8 cannot travel in a proto string; the hub itself refuses it cleanly.
  CHECK(s.env.hub->invoke("news", std::string("{\"query\":\"\xFF\xFE\"}")).error == "bad_arguments");
}

TEST_CASE("arguments that are not a JSON object are bad_arguments even when the tool is offline") {
  // Issue 19: `nadine tools call weather '{bad json'` answered "offline", sending the caller to
  // retry later with the same broken request.
  ServiceEnv s(false);
  grpc::Status status;
  CHECK(s.invoke("weather", "{bad json", &status).error() == "bad_arguments");
  CHECK(status.ok());
  CHECK(s.invoke("news", "[1, 2]", &status).error() == "bad_arguments");
  // Well-formed arguments to an offline tool still say offline.
  CHECK(s.invoke("weather", R"({"location":"Geneva","days":1})", &status).error() == "offline");
}

TEST_CASE("gRPC server has the health service on") {
  ServiceEnv s(false);
  CHECK(s.running.server->raw()->GetHealthCheckService() != nullptr);
}
