// libFuzzer entry: the MCAP reader (libs/recording), which the spy runs on recordings from anywhere
// (a crash, another tool, a download). The input is the file. Properties: open() either refuses
// with an error or gives a summary; read_messages() delivers messages in log_time order, each on
// the channel it names; verify() answers; nothing allocates what the file merely claims.
#include <sys/mman.h>
#include <unistd.h>

#include <string>

#include "fuzz_support.h"
#include "nadine/recording/mcap.h"

using nadine::fuzz::violated;
namespace mcap = nadine::recording::mcap;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // The reader takes a path: an anonymous in-memory file gives it one without touching the disk.
  const int fd = memfd_create("fuzz_mcap", 0);
  if (fd < 0) violated("memfd_create");
  for (std::size_t at = 0; at < size;) {
    const ssize_t n = ::write(fd, data + at, size - at);
    if (n <= 0) violated("write to memfd");
    at += static_cast<std::size_t>(n);
  }
  const std::string path = "/proc/self/fd/" + std::to_string(fd);
  {
    auto reader = mcap::Reader::open(path);
    if (reader.ok()) {
      auto& r = **reader;
      std::uint64_t last_time = 0;
      std::size_t count = 0;
      for (bool check_crcs : {true, false}) {
        last_time = 0;
        count = 0;
        mcap::ReadOptions options;
        options.check_crcs = check_crcs;
        const auto status = r.read_messages(
            [&](const mcap::Channel& channel, const mcap::Message& message) {
              if (message.channel_id != channel.id) violated("MCAP: message delivered with another channel");
              if (message.log_time < last_time) violated("MCAP: messages out of log_time order");
              last_time = message.log_time;
              return ++count < 100000;
            },
            options);
        (void)status;
      }
      (void)r.verify();
    }
  }
  ::close(fd);
  return 0;
}
