// nadine-replay-http: serves recorded HTTP exchanges from a YAML map, for the demo and manual runs.
//   nadine-replay-http --dir shared/data/fixtures --map replay.yaml [--port 0] [--host 127.0.0.1]
// Prints "listening on http://127.0.0.1:<port>" once ready; runs until SIGINT/SIGTERM, then lists
// the requests that matched no recording.
#include "nadine/common/lifecycle.h"
#include "nadine/replay_http/replay_server.h"

#include <cstdio>
#include <iostream>
#include <string>

namespace {

int usage(const char* why) {
  std::cerr << "nadine-replay-http: " << why << "\n"
            << "usage: nadine-replay-http --map FILE.yaml [--dir DIR] [--port N] [--host ADDR]\n"
            << "  --map   routes to serve (see tests/support/replay_http/README.md)\n"
            << "  --dir   folder the map's 'file:' entries are relative to (default: the map's folder)\n"
            << "  --port  port to listen on (default 0: the OS chooses, printed at start)\n"
            << "  --host  address to bind (default 127.0.0.1)\n";
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::string map_file;
  std::string dir;
  std::string host = "127.0.0.1";
  int port = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&]() -> const char* { return i + 1 < argc ? argv[++i] : nullptr; };
    if (arg == "--help" || arg == "-h") return usage("serves recorded HTTP responses"), 0;
    const char* v = value();
    if (!v) return usage(("missing value after " + arg).c_str());
    if (arg == "--map") {
      map_file = v;
    } else if (arg == "--dir") {
      dir = v;
    } else if (arg == "--host") {
      host = v;
    } else if (arg == "--port") {
      try {
        port = std::stoi(v);
      } catch (const std::exception&) {
        return usage("--port needs a number");
      }
      if (port < 0 || port > 65535) return usage("--port out of range");
    } else {
      return usage(("unknown option " + arg).c_str());
    }
  }
  if (map_file.empty()) return usage("--map is required");
  if (dir.empty()) dir = std::filesystem::path(map_file).parent_path().string();

  auto server = nadine::replay::ReplayServer::start(host, port);
  if (!server) {
    std::cerr << "nadine-replay-http: " << server.error().describe() << "\n";
    return 1;
  }
  if (auto loaded = (*server)->load_map(map_file, dir); !loaded) {
    std::cerr << "nadine-replay-http: " << loaded.error().describe() << "\n";
    return 1;
  }
  nadine::install_stop_handlers();
  std::cout << "listening on " << (*server)->base_url() << std::endl;
  while (!nadine::wait_for_stop(std::chrono::milliseconds(500))) {
  }
  (*server)->stop();
  const auto misses = (*server)->misses();
  std::cerr << "nadine-replay-http: " << (*server)->requests().size() << " requests, " << misses.size()
            << " without a recording\n";
  for (const auto& miss : misses) std::cerr << "  miss: " << miss.method << " " << miss.host << miss.path << "\n";
  return 0;
}
