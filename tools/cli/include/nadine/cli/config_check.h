#pragma once
// The whole robot config checked at once: every top-level section through the reader of the
// service (or tool) that owns it, so a typo in `affect:` is found whoever asks. Reads only: no
// port, device, file or folder is opened for writing. Used by nadine-check-config, which every
// service's --check-config and `nadine up` run.
#include <string>
#include <vector>

namespace nadine::cli {

struct ConfigCheckResult {
  std::vector<std::string> errors;   // "file:line: section.key: message", one per failing section
  std::vector<std::string> checked;  // the sections read
  bool ok() const { return errors.empty(); }
};

ConfigCheckResult check_robot_config(const std::string& config_path);

}  // namespace nadine::cli
