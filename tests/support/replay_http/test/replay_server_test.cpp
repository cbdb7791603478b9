#include "nadine/replay_http/replay_server.h"

#include <catch2/catch.hpp>
#include <curl/curl.h>

#include <fstream>

namespace {

using nadine::replay::ReplayServer;
using nadine::replay::Route;

struct Reply {
  long status = 0;
  std::string body;
  std::string content_type;
  std::string transfer_encoding;
  int writes = 0;  // how many pieces libcurl handed over
};

std::size_t on_body(char* data, std::size_t size, std::size_t count, void* user) {
  auto* r = static_cast<Reply*>(user);
  r->body.append(data, size * count);
  ++r->writes;
  return size * count;
}

std::size_t on_header(char* data, std::size_t size, std::size_t count, void* user) {
  auto* r = static_cast<Reply*>(user);
  std::string line(data, size * count);
  std::string lower = line;
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (lower.rfind("transfer-encoding:", 0) == 0) r->transfer_encoding = lower.substr(18);
  if (lower.rfind("content-type:", 0) == 0) r->content_type = line.substr(13);
  return size * count;
}

Reply get(const std::string& url, const std::string& extra_header = "") {
  Reply r;
  CURL* h = curl_easy_init();
  curl_easy_setopt(h, CURLOPT_URL, url.c_str());
  curl_easy_setopt(h, CURLOPT_WRITEFUNCTION, on_body);
  curl_easy_setopt(h, CURLOPT_WRITEDATA, &r);
  curl_easy_setopt(h, CURLOPT_HEADERFUNCTION, on_header);
  curl_easy_setopt(h, CURLOPT_HEADERDATA, &r);
  curl_easy_setopt(h, CURLOPT_USERAGENT, "replay-test/1");
  curl_easy_setopt(h, CURLOPT_TIMEOUT_MS, 20000L);
  curl_slist* headers = nullptr;
  if (!extra_header.empty()) headers = curl_slist_append(headers, extra_header.c_str());
  if (headers) curl_easy_setopt(h, CURLOPT_HTTPHEADER, headers);
  if (curl_easy_perform(h) == CURLE_OK) curl_easy_getinfo(h, CURLINFO_RESPONSE_CODE, &r.status);
  curl_slist_free_all(headers);
  curl_easy_cleanup(h);
  return r;
}

std::string fixture(const std::string& name) { return std::string(NADINE_SHARED_DIR) + "/data/fixtures/" + name; }

Route json_route(const std::string& path, std::map<std::string, std::string> query, const std::string& body) {
  Route r;
  r.path = path;
  r.query = std::move(query);
  r.response.body = body;
  r.response.headers = {{"Content-Type", "application/json"}};
  return r;
}

}  // namespace

TEST_CASE("replay answers a route whose query is a subset of the request's") {
  auto server = ReplayServer::start();
  REQUIRE(server);
  (*server)->add(json_route("/v1/search", {{"name", "Geneva"}}, R"({"ok":1})"));
  const Reply r = get((*server)->base_url() + "/v1/search?count=5&name=Geneva");
  CHECK(r.status == 200);
  CHECK(r.body == R"({"ok":1})");
  REQUIRE((*server)->requests().size() == 1);
  CHECK((*server)->requests()[0].matched);
  CHECK((*server)->requests()[0].query.at("count") == "5");
  CHECK((*server)->requests()[0].header("User-Agent") == "replay-test/1");
}

TEST_CASE("replay exact query match refuses extra parameters and misses are 404 with the nearest key") {
  auto server = ReplayServer::start();
  REQUIRE(server);
  Route exact = json_route("/v1/search", {{"name", "Geneva"}}, "{}");
  exact.query_exact = true;
  (*server)->add(exact);
  const Reply r = get((*server)->base_url() + "/v1/search?name=Geneva&count=5");
  CHECK(r.status == 404);
  CHECK(r.body.find("no recorded response") != std::string::npos);
  CHECK(r.body.find("/v1/search?name=Geneva") != std::string::npos);
  REQUIRE((*server)->misses().size() == 1);
  CHECK((*server)->misses()[0].path == "/v1/search");
}

TEST_CASE("replay decodes query values and drops credential parameters before matching") {
  auto server = ReplayServer::start();
  REQUIRE(server);
  (*server)->add(json_route("/search", {{"q", "AC/DC tour"}}, "{}"));
  const Reply r = get((*server)->base_url() + "/search?q=AC%2FDC%20tour&apikey=secret123");
  CHECK(r.status == 200);
  REQUIRE((*server)->requests().size() == 1);
  CHECK((*server)->requests()[0].query.count("apikey") == 0);
}

TEST_CASE("replay selects the recorded host by the /_host/ prefix or the Host header") {
  auto server = ReplayServer::start();
  REQUIRE(server);
  Route en = json_route("/api/rest_v1/page/summary/Tokyo", {}, R"({"host":"en"})");
  en.host = "en.wikipedia.org";
  Route de = json_route("/api/rest_v1/page/summary/Tokyo", {}, R"({"host":"de"})");
  de.host = "de.wikipedia.org";
  (*server)->add(en);
  (*server)->add(de);
  CHECK(get((*server)->host_url("de.wikipedia.org") + "/api/rest_v1/page/summary/Tokyo").body == R"({"host":"de"})");
  CHECK(get((*server)->base_url() + "/api/rest_v1/page/summary/Tokyo", "Host: en.wikipedia.org").body ==
        R"({"host":"en"})");
  CHECK(get((*server)->base_url() + "/api/rest_v1/page/summary/Tokyo").status == 404);
}

TEST_CASE("replay matches a path as sent, so an encoded slash stays one segment") {
  auto server = ReplayServer::start();
  REQUIRE(server);
  (*server)->add(json_route("/page/summary/AC%2FDC", {}, R"({"t":"acdc"})"));
  CHECK(get((*server)->base_url() + "/page/summary/AC%2FDC").body == R"({"t":"acdc"})");
  CHECK((*server)->requests().back().raw_path == "/page/summary/AC%2FDC");
}

TEST_CASE("replay sends recorded status and headers, including redirects") {
  auto server = ReplayServer::start();
  REQUIRE(server);
  Route moved;
  moved.path = "/old";
  moved.response.status = 301;
  moved.response.headers = {{"Location", "/new"}, {"Content-Type", "text/plain"}};
  (*server)->add(moved);
  Route limited = json_route("/limited", {}, R"({"error":true,"reason":"Minutely API request limit exceeded"})");
  limited.response.status = 429;
  limited.response.headers.emplace_back("Retry-After", "7");
  (*server)->add(limited);
  CHECK(get((*server)->base_url() + "/old").status == 301);
  const Reply r = get((*server)->base_url() + "/limited");
  CHECK(r.status == 429);
  CHECK(r.body.find("Minutely") != std::string::npos);
}

TEST_CASE("replay routes with a use count give way to the next route") {
  auto server = ReplayServer::start();
  REQUIRE(server);
  Route first = json_route("/x", {}, "first");
  first.times = 1;
  (*server)->add(first);
  (*server)->add(json_route("/x", {}, "second"));
  CHECK(get((*server)->base_url() + "/x").body == "first");
  CHECK(get((*server)->base_url() + "/x").body == "second");
  CHECK(get((*server)->base_url() + "/x").body == "second");
}

TEST_CASE("replay streams an SSE fixture chunked in seeded pieces and the bytes arrive intact") {
  auto server = ReplayServer::start();
  REQUIRE(server);
  auto response = nadine::replay::response_from_file(fixture("openai_chat_stream_tool_call_gpt35.sse"));
  REQUIRE(response);
  REQUIRE(response->stream.has_value());
  response->stream->piece_max = 8;
  const std::string expected = response->body;
  const auto pieces = nadine::replay::split_pieces(expected, *response->stream);
  CHECK(pieces.size() >= expected.size() / 8);
  Route route;
  route.method = "POST";
  route.path = "/v1/chat/completions";
  route.response = response.value();
  (*server)->add(route);
  Route get_route = route;
  get_route.method = "GET";
  (*server)->add(get_route);
  const Reply r = get((*server)->base_url() + "/v1/chat/completions");
  CHECK(r.status == 200);
  CHECK(r.body == expected);
  CHECK(r.transfer_encoding.find("chunked") != std::string::npos);
  CHECK(r.content_type.find("text/event-stream") != std::string::npos);
}

TEST_CASE("replay frames .chunks.jsonl files as SSE ending in [DONE]") {
  auto response = nadine::replay::response_from_file(fixture("compat_groq_stream_tool_call.chunks.jsonl"));
  REQUIRE(response);
  CHECK(response->body.rfind("data: {", 0) == 0);
  CHECK(response->body.size() > 20);
  CHECK(response->body.substr(response->body.size() - 14) == "data: [DONE]\n\n");
}

TEST_CASE("replay stream variants: CRLF, ping comments and a cut before [DONE]") {
  nadine::replay::StreamOptions o;
  const std::string body = "data: {\"a\":1}\n\ndata: [DONE]\n\n";
  o.cut_before_done = true;
  CHECK(nadine::replay::stream_variant(body, o) == "data: {\"a\":1}\n\n");
  o = {};
  o.keepalive_comments = true;
  CHECK(nadine::replay::stream_variant(body, o) == "data: {\"a\":1}\n\n: ping\n\ndata: [DONE]\n\n: ping\n\n");
  o = {};
  o.crlf = true;
  CHECK(nadine::replay::stream_variant("data: x\n\n", o) == "data: x\r\n\r\n");
}

TEST_CASE("replay split_pieces is deterministic for a seed and covers the body") {
  nadine::replay::StreamOptions o;
  o.seed = 42;
  o.piece_min = 1;
  o.piece_max = 5;
  const std::string body(100, 'x');
  const auto a = nadine::replay::split_pieces(body, o);
  const auto b = nadine::replay::split_pieces(body, o);
  CHECK(a == b);
  std::string joined;
  for (const auto& p : a) {
    CHECK(p.size() <= 5);
    joined += p;
  }
  CHECK(joined == body);
}

TEST_CASE("replay loads a YAML map with files, inline bodies and headers") {
  const std::string dir = std::string(NADINE_BINARY_DIR) + "/replay_map_test";
  std::filesystem::create_directories(dir);
  {
    std::ofstream map(dir + "/map.yaml");
    map << "routes:\n"
           "  - path: /v1/search\n"
           "    host: geocoding-api.open-meteo.com\n"
           "    query: {name: Enschede}\n"
           "    file: " << fixture("openmeteo_geocoding_enschede.json") << "\n"
           "  - path: /api/v2/doc/doc\n"
           "    status: 429\n"
           "    body: Please limit requests to one every 5 seconds\n"
           "    headers: {Retry-After: '5'}\n";
  }
  auto server = ReplayServer::start();
  REQUIRE(server);
  auto loaded = (*server)->load_map(dir + "/map.yaml", "/");
  REQUIRE(loaded.ok());
  const Reply geo = get((*server)->host_url("geocoding-api.open-meteo.com") + "/v1/search?name=Enschede&count=5");
  CHECK(geo.status == 200);
  CHECK(geo.body.find("Enschede") != std::string::npos);
  const Reply gdelt = get((*server)->base_url() + "/api/v2/doc/doc?query=x");
  CHECK(gdelt.status == 429);
  CHECK(gdelt.body == "Please limit requests to one every 5 seconds");
}

TEST_CASE("replay map errors name the file and the route") {
  const std::string dir = std::string(NADINE_BINARY_DIR) + "/replay_map_test";
  std::filesystem::create_directories(dir);
  {
    std::ofstream map(dir + "/bad.yaml");
    map << "routes:\n  - method: GET\n    status: 200\n";
  }
  auto server = ReplayServer::start();
  REQUIRE(server);
  auto loaded = (*server)->load_map(dir + "/bad.yaml", dir);
  REQUIRE_FALSE(loaded.ok());
  CHECK(loaded.error().message.find("bad.yaml") != std::string::npos);
  CHECK(loaded.error().message.find("'path' is required") != std::string::npos);
}

TEST_CASE("replay holds a request until released, so a client timeout is deterministic") {
  auto server = ReplayServer::start();
  REQUIRE(server);
  Route held = json_route("/slow", {}, "late");
  held.response.hold = true;
  (*server)->add(held);
  Reply r;
  CURL* h = curl_easy_init();
  const std::string url = (*server)->base_url() + "/slow";
  curl_easy_setopt(h, CURLOPT_URL, url.c_str());
  curl_easy_setopt(h, CURLOPT_TIMEOUT_MS, 200L);
  curl_easy_setopt(h, CURLOPT_WRITEFUNCTION, on_body);
  curl_easy_setopt(h, CURLOPT_WRITEDATA, &r);
  CHECK(curl_easy_perform(h) == CURLE_OPERATION_TIMEDOUT);
  curl_easy_cleanup(h);
  (*server)->release_held();
}
