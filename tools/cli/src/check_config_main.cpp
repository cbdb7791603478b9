// nadine-check-config [--config FILE] [--quiet]: the whole robot config, every section through the
// reader of the service that owns it. Exit 0 valid, 2 not (each error on stderr, naming file, line
// and key). Reads only. `nadine check-config`, `nadine up` and every service's --check-config run it.
#include <CLI/CLI.hpp>
#include <cstdio>

#include "nadine/cli/config_check.h"
#include "nadine/common/log.h"
#include "nadine/common/robot_config.h"

int main(int argc, char** argv) {
  CLI::App app("checks the whole robot config: every section, through each service's own reader; "
               "binds, opens and writes nothing. Exit 0: valid, 2: not.",
               "nadine check-config");
  std::string config_path;
  bool quiet = false;
  app.add_option("--config", config_path, "the robot config (default: $NADINE_CONFIG, else configs/default.yaml)")
      ->type_name("FILE");
  app.add_flag("-q,--quiet", quiet, "print nothing when the config is valid");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  nadine::log::init("check-config", "warn");
  const std::string path = nadine::resolve_config_path(config_path);
  const nadine::cli::ConfigCheckResult result = nadine::cli::check_robot_config(path);
  for (const std::string& error : result.errors) std::fprintf(stderr, "config error: %s\n", error.c_str());
  if (!result.ok()) return 2;
  if (!quiet) std::printf("config %s is valid (%zu sections checked)\n", path.c_str(), result.checked.size());
  return 0;
}
