// nadine-security (`nadine security ...`): the robot's keystore for DDS Security and gRPC TLS.
//
//   nadine security init DIR [--days N] [--host-address A]...
//   nadine security add NAME [--keystore DIR] [--publish T...] [--subscribe T...] [--grpc-only]
//                            [--days N] [--start YYYY-MM-DD] [--host-address A]...
//   nadine security check DIR [--warn-days N]
//   nadine security grants            what the topic table grants each identity
//
// See tools/security/README.md.
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <string>
#include <vector>

#include "nadine/dds/topics.h"
#include "nadine/security_tool/keystore_builder.h"

namespace st = nadine::security_tool;

namespace {

int usage() {
  std::puts(
      "usage: nadine security COMMAND ...\n"
      "  init DIR [--days N] [--host-address A]...\n"
      "      a new keystore: identity CA, permissions CA, signed governance, and a certificate, key and\n"
      "      signed permissions for every identity of the topic table (plus the gRPC-only CLIs)\n"
      "      --days: validity of each identity (default 365; the CAs get ten times as long)\n"
      "      --host-address: an IP address or DNS name gRPC servers are dialled at (127.0.0.1 and\n"
      "      localhost always are); repeat it for every host of a multi-machine robot\n"
      "  add NAME [--keystore DIR] [--publish T...] [--subscribe T...] [--grpc-only] [--days N]\n"
      "           [--start YYYY-MM-DD] [--host-address A]... [--cyclone]\n"
      "      a new identity, or a new certificate and permissions for an existing one (rotation).\n"
      "      Without --publish/--subscribe an identity of the topic table gets the table's grants.\n"
      "      --cyclone: the identity runs on Cyclone DDS, like the spy (see tools/security/README.md)\n"
      "      DIR defaults to $NADINE_KEYSTORE\n"
      "  check DIR [--warn-days N]\n"
      "      what expires when; exits 1 when anything has expired or does not verify\n"
      "  grants\n"
      "      what the topic table lets each identity publish and subscribe");
  return 2;
}

struct Args {
  std::vector<std::string> positional;
  std::vector<std::string> publish, subscribe, hosts;
  std::string keystore, start;
  int days = 365;
  int warn_days = 30;
  bool grpc_only = false;
  bool cyclone = false;
};

// The whole value as a number, or an error naming the flag (not std::stoi's "stoi").
int whole_number(const std::string& flag, const std::string& text) {
  std::size_t used = 0;
  int n = 0;
  try {
    n = std::stoi(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (text.empty() || used != text.size()) throw std::invalid_argument(flag + ": '" + text + "' is not a whole number");
  return n;
}

Args parse(int argc, char** argv) {
  Args a;
  for (int i = 2; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw std::invalid_argument(arg + " needs a value");
      return argv[++i];
    };
    auto values = [&](std::vector<std::string>& out) {
      while (i + 1 < argc && std::string(argv[i + 1]).rfind("--", 0) != 0) out.push_back(argv[++i]);
    };
    if (arg == "--publish") {
      values(a.publish);
    } else if (arg == "--subscribe") {
      values(a.subscribe);
    } else if (arg == "--host-address") {
      a.hosts.push_back(value());
    } else if (arg == "--keystore") {
      a.keystore = value();
    } else if (arg == "--start") {
      a.start = value();
    } else if (arg == "--days") {
      a.days = whole_number("--days", value());
      if (a.days < 1 || a.days > 36500) throw std::invalid_argument("--days must be in [1, 36500]");
    } else if (arg == "--warn-days") {
      a.warn_days = whole_number("--warn-days", value());
    } else if (arg == "--cyclone") {
      a.cyclone = true;
    } else if (arg == "--grpc-only") {
      a.grpc_only = true;
    } else if (arg.rfind("--", 0) == 0) {
      throw std::invalid_argument("unknown option " + arg);
    } else {
      a.positional.push_back(arg);
    }
  }
  return a;
}

st::IssueOptions issue_options(const Args& a) {
  st::IssueOptions o;
  o.days = a.days;
  o.host_addresses = a.hosts;
  o.cyclone = a.cyclone;
  if (!a.start.empty()) {
    std::tm tm{};
    if (strptime(a.start.c_str(), "%Y-%m-%d", &tm) == nullptr)
      throw std::invalid_argument("--start wants YYYY-MM-DD");
    o.not_before = std::chrono::system_clock::from_time_t(timegm(&tm));
  }
  return o;
}

void print_grants(const std::string& name, const std::optional<st::Grants>& grants) {
  if (!grants) {
    std::printf("%-18s gRPC only (no DDS permissions)\n", name.c_str());
    return;
  }
  auto join = [](const std::vector<std::string>& v) {
    std::string s;
    for (const auto& t : v) s += (s.empty() ? "" : " ") + t;
    return s.empty() ? std::string("-") : s;
  };
  std::printf("%-18s publish:   %s\n%-18s subscribe: %s\n", name.c_str(), join(grants->publish).c_str(), "",
              join(grants->subscribe).c_str());
}

int cmd_init(const Args& a) {
  if (a.positional.size() != 1) return usage();
  const auto st = st::init_keystore(a.positional[0], issue_options(a));
  if (!st) {
    std::fprintf(stderr, "nadine security init: %s\n", st.error().message.c_str());
    return 1;
  }
  std::printf("keystore %s: identity CA, permissions CA, governance and %zu identities\n",
              a.positional[0].c_str(), st::default_identities().size());
  std::printf("use it: export NADINE_KEYSTORE=%s (or dds.keystore in the config)\n", a.positional[0].c_str());
  return 0;
}

int cmd_add(const Args& a) {
  if (a.positional.size() != 1) return usage();
  std::string dir = a.keystore;
  if (dir.empty()) {
    const char* env = std::getenv("NADINE_KEYSTORE");
    if (env == nullptr || *env == '\0') {
      std::fprintf(stderr, "nadine security add: say which keystore: --keystore DIR or NADINE_KEYSTORE\n");
      return 2;
    }
    dir = env;
  }
  const std::string& name = a.positional[0];
  std::optional<st::Grants> grants;
  if (!a.grpc_only) {
    st::Grants g;
    if (a.publish.empty() && a.subscribe.empty()) {
      const auto table = nadine::dds::grants_of(name);
      g.publish.assign(table.publish.begin(), table.publish.end());
      g.subscribe.assign(table.subscribe.begin(), table.subscribe.end());
      if (g.publish.empty() && g.subscribe.empty()) {
        std::fprintf(stderr,
                     "nadine security add: the topic table grants '%s' nothing; give --publish/--subscribe "
                     "topics or --grpc-only\n",
                     name.c_str());
        return 2;
      }
    } else {
      g.publish = a.publish;
      g.subscribe = a.subscribe;
      for (const auto* list : {&g.publish, &g.subscribe}) {
        for (const std::string& t : *list) {
          if (nadine::dds::find_topic(t) == nullptr && t.find('*') == std::string::npos)
            std::fprintf(stderr, "nadine security add: note: '%s' is not a topic of the table\n", t.c_str());
        }
      }
    }
    grants = g;
  }
  const auto st = st::add_identity(dir, name, grants, issue_options(a));
  if (!st) {
    std::fprintf(stderr, "nadine security add: %s\n", st.error().message.c_str());
    return 1;
  }
  std::printf("identity %s in %s:\n", name.c_str(), dir.c_str());
  print_grants(name, grants);
  return 0;
}

int cmd_check(const Args& a) {
  if (a.positional.size() != 1) return usage();
  const auto now = std::chrono::system_clock::now();
  auto lines = st::check_keystore(a.positional[0], now);
  if (!lines) {
    std::fprintf(stderr, "nadine security check: %s\n", lines.error().message.c_str());
    return 1;
  }
  int bad = 0;
  int soon = 0;
  for (const auto& line : *lines) {
    const auto days = std::chrono::duration_cast<std::chrono::hours>(line.expires - now).count() / 24;
    std::string state = "ok";
    if (!line.ok) {
      state = "FAIL: " + line.problem;
      ++bad;
    } else if (days < a.warn_days) {
      state = "expires in " + std::to_string(days) + " days";
      ++soon;
    }
    std::printf("%-18s %-70s %s\n", line.what.c_str(), line.detail.c_str(), state.c_str());
  }
  std::printf("%d failing, %d expiring within %d days, %zu checked\n", bad, soon, a.warn_days, lines->size());
  return bad == 0 ? 0 : 1;
}

int cmd_grants() {
  for (const auto& plan : st::default_identities()) print_grants(plan.name, plan.dds);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  // --help / -h anywhere (also after a command): the usage on stdout, exit 0, nothing done.
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--help" || arg == "-h" || (i == 1 && arg == "help")) return usage(), 0;
  }
  if (argc < 2) return usage();
  const std::string command = argv[1];
  try {
    const Args a = parse(argc, argv);
    if (command == "init") return cmd_init(a);
    if (command == "add") return cmd_add(a);
    if (command == "check") return cmd_check(a);
    if (command == "grants") return cmd_grants();
    return usage();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "nadine security %s: %s\n", command.c_str(), e.what());
    return 2;
  }
}
