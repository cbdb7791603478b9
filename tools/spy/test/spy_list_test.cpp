// `nadine spy list` prints what it measured, not the topic table's nominal rate: a writer that
// publishes shows a measured rate, a writer that publishes nothing shows "no samples" (the table
// says 30 Hz for the camera), a topic without writers "-". The real nadine-spy against Fast DDS.
#include <atomic>
#include <catch2/catch.hpp>
#include <cstdio>
#include <regex>
#include <sstream>
#include <thread>

#include "nadine/dds/endpoint.h"
#include "nadine/dds/test_participants.h"

namespace ndds = nadine::dds;
using namespace std::chrono_literals;

namespace {

std::string run(const std::string& command) {
  std::string out;
  if (std::FILE* p = ::popen((command + " 2>&1").c_str(), "r")) {
    char buf[4096];
    for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) out.append(buf, n);
    ::pclose(p);
  }
  return out;
}

std::string line_of(const std::string& out, const std::string& topic) {
  std::istringstream lines(out);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind(topic + " ", 0) == 0) return line;
  }
  return "";
}

}  // namespace

TEST_CASE("spy list shows measured rates: a talking writer, a silent one, and none") {
  auto talk = ndds::Publisher<nadine::Utterance>::create(ndds::testing::participant("services"),
                                                         ndds::topics::kUtterance)
                  .value();
  auto camera = ndds::Publisher<nadine::VideoFrame>::create(ndds::testing::participant("services"),
                                                            ndds::topics::kVideoFrame)
                    .value();  // announced, never writes
  std::atomic<bool> running{true};
  std::thread writer([&] {
    for (int i = 0; running; ++i) {
      nadine::Utterance u;
      u.utterance_id("u" + std::to_string(i));
      u.text("line " + std::to_string(i));
      talk->write(u);
      std::this_thread::sleep_for(20ms);  // the writer's pace, not a synchronisation
    }
  });
  const char* bin_dir = std::getenv("NADINE_BIN_DIR");
  const std::string spy =
      (bin_dir ? std::string(bin_dir) : std::string(NADINE_BINARY_DIR) + "/bin") + "/nadine-spy";
  const std::string out = run(spy + " list --domain " + std::to_string(ndds::testing::test_domain()) +
                              " --wait-ms 3000 --window 1");
  running = false;
  writer.join();
  INFO(out);
  CHECK(std::regex_search(out, std::regex("TOPIC\\s+TYPE\\s+WRITERS\\s+READERS\\s+RATE\\s+NOMINAL")));
  const std::string utterance = line_of(out, "perception/utterance");
  const std::string video = line_of(out, "sensor/video_frame");
  const std::string affect = line_of(out, "affect/state");
  std::smatch hz;
  REQUIRE(std::regex_search(utterance, hz, std::regex("\\s1\\s+0\\s+(\\d+\\.\\d\\d) Hz\\s")));
  CHECK(std::stod(hz[1].str()) > 0);
  CHECK(
      std::regex_search(video, std::regex("\\s1\\s+0\\s+no samples\\s+15-30 Hz")));  // measured, then nominal
  CHECK(std::regex_search(affect, std::regex("\\s0\\s+0\\s+-\\s")));
}
