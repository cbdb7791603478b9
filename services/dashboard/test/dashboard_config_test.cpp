#include <catch2/catch.hpp>

#include "nadine/dashboard/dashboard_state.h"

using nadine::ConfigError;
using nadine::ConfigNode;
using nadine::dashboard::parse_listen_address;
using nadine::dashboard::read_dashboard_config;

TEST_CASE("the dashboard config has defaults and reads every key", "[dashboard]") {
  auto defaults = read_dashboard_config(ConfigNode::parse("{}"));
  CHECK(defaults.listen == "127.0.0.1:8080");
  auto c = read_dashboard_config(ConfigNode::parse("listen: 127.0.0.1:0\nmax_chat_lines: 5\nrate_window_ms: 2000\n"));
  CHECK(c.listen == "127.0.0.1:0");
  CHECK(c.max_chat_lines == 5);
  CHECK(c.rate_window_ms == 2000);
}

TEST_CASE("the dashboard config rejects bad values and unknown keys", "[dashboard]") {
  CHECK_THROWS_AS(read_dashboard_config(ConfigNode::parse("listen: 0.0.0.0:8080")), ConfigError);
  CHECK_THROWS_AS(read_dashboard_config(ConfigNode::parse("listen: 127.0.0.1")), ConfigError);
  CHECK_THROWS_AS(read_dashboard_config(ConfigNode::parse("max_chat_lines: 0")), ConfigError);
  CHECK_THROWS_AS(read_dashboard_config(ConfigNode::parse("colour: blue")), ConfigError);
}

TEST_CASE("listen addresses must be loopback host:port", "[dashboard]") {
  auto a = parse_listen_address("127.0.0.1:8080");
  REQUIRE(a);
  CHECK(a->host == "127.0.0.1");
  CHECK(a->port == 8080);
  CHECK(parse_listen_address("localhost:0"));
  CHECK_FALSE(parse_listen_address("192.168.1.2:80"));
  CHECK_FALSE(parse_listen_address("127.0.0.1:99999"));
  CHECK_FALSE(parse_listen_address("127.0.0.1:8o"));
  CHECK_FALSE(parse_listen_address(":80"));
  CHECK_FALSE(parse_listen_address("127.0.0.1:"));
}
