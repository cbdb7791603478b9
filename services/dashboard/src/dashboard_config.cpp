#include <cctype>
#include <string>

#include "nadine/dashboard/dashboard_state.h"

namespace nadine::dashboard {

std::optional<ListenAddress> parse_listen_address(const std::string& listen) {
  const std::size_t colon = listen.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 >= listen.size()) return std::nullopt;
  ListenAddress out;
  out.host = listen.substr(0, colon);
  const std::string port = listen.substr(colon + 1);
  for (char c : port) {
    if (!std::isdigit(static_cast<unsigned char>(c))) return std::nullopt;
  }
  if (port.size() > 5) return std::nullopt;
  out.port = std::stoi(port);
  if (out.port > 65535) return std::nullopt;
  // The dashboard has no authentication: it must never listen beyond this machine.
  const bool loopback = out.host == "localhost" || out.host == "::1" || out.host.rfind("127.", 0) == 0;
  if (!loopback) return std::nullopt;
  return out;
}

DashboardConfig read_dashboard_config(ConfigNode node) {
  DashboardConfig c;
  node.get("listen", c.listen);
  if (!parse_listen_address(c.listen)) {
    node.fail("listen", "'" + c.listen + "' is not a loopback host:port (e.g. 127.0.0.1:8080; port 0 = any)");
  }
  node.get("max_chat_lines", c.max_chat_lines, 1, 100000);
  node.get("max_mood_points", c.max_mood_points, 2, 100000);
  node.get("mood_sample_ms", c.mood_sample_ms, 0, 600000);
  node.get("max_events", c.max_events, 16, 1000000);
  node.get("face_event_ms", c.face_event_ms, 0, 10000);
  node.get("rate_window_ms", c.rate_window_ms, 100, 600000);
  node.get("max_rate_samples", c.max_rate_samples, 2, 1000000);
  node.get("heartbeat_timeout_ms", c.heartbeat_timeout_ms, 100, 600000);
  node.get("max_users", c.max_users, 1, 10000);
  node.get("health_period_ms", c.health_period_ms, 50, 600000);
  node.get("max_retrieved_chars", c.max_retrieved_chars, 0, 10000000);
  node.finish();
  return c;
}

}  // namespace nadine::dashboard
