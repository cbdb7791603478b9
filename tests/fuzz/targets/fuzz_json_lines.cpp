// libFuzzer entry: the spy's JSON lines recordings (libs/recording). The input is the file.
// Properties: read_json_lines() refuses with an error or gives samples in time order; no exception
// leaves it (nlohmann throws on bad UTF-8 and on wrong types).
#include <sys/mman.h>
#include <unistd.h>

#include <string>

#include "fuzz_support.h"
#include "nadine/recording/json_lines.h"

using nadine::fuzz::violated;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const int fd = memfd_create("fuzz_json_lines", 0);
  if (fd < 0) violated("memfd_create");
  for (std::size_t at = 0; at < size;) {
    const ssize_t n = ::write(fd, data + at, size - at);
    if (n <= 0) violated("write to memfd");
    at += static_cast<std::size_t>(n);
  }
  {
    auto recording = nadine::recording::read_json_lines("/proc/self/fd/" + std::to_string(fd));
    if (recording.ok()) {
      for (std::size_t i = 1; i < recording->samples.size(); ++i) {
        if (recording->samples[i].t_ns < recording->samples[i - 1].t_ns) violated("JSON lines: samples out of time order");
      }
    }
  }
  ::close(fd);
  return 0;
}
