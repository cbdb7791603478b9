// vision: faces found, tracked, identified and read from sensor/video_frame; who is here on
// perception/user_state. See README.md for the contract.
#include <chrono>
#include <filesystem>

#include "nadine/common/log.h"
#include "nadine/dds/service_node.h"
#include "nadine/vision/vision_adapter.h"
#include "nadine/vision/vision_config.h"

int main(int argc, char** argv) {
  return nadine::dds::run_service(argc, argv, "vision", [](nadine::dds::ServiceContext& ctx) {
    nadine::vision::VisionConfig config = nadine::vision::read_vision_config(ctx.config().child("vision"));
    // A relative gallery directory lives in the robot's data directory.
    if (!config.identity.gallery_dir.empty() && std::filesystem::path(config.identity.gallery_dir).is_relative()) {
      config.identity.gallery_dir = (std::filesystem::path(ctx.data_dir()) / config.identity.gallery_dir).string();
    }
    auto adapter = nadine::vision::VisionAdapter::create(ctx.participant(), config, nadine::SystemClock::instance());
    if (!adapter) {
      nadine::log::error("vision: {}", adapter.error().describe());
      return 1;
    }
    ctx.activate();
    // Frames arrive on a listener thread; the loop processes the newest one as soon as it can.
    ctx.spin([&] {
      while ((*adapter)->tick()) {
      }
    }, std::chrono::milliseconds(5));
    return 0;
  });
}
