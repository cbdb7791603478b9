#pragma once
// Binds the VisionPipeline to DDS: sensor/video_frame (+ memory/event forget, perception/
// voice_activity direction) in; perception/faces and perception/user_state out. The only vision
// code that knows DDS; its header stays free of DDS headers.
#include <cstdint>
#include <memory>

#include "nadine/common/clock.h"
#include "nadine/common/result.h"
#include "nadine/vision/vision_config.h"

namespace nadine::dds {
class Participant;
}

namespace nadine::vision {

class VisionAdapter {
 public:
  static Result<std::unique_ptr<VisionAdapter>> create(std::shared_ptr<dds::Participant> participant,
                                                       const VisionConfig& config, const Clock& clock);
  ~VisionAdapter();

  // Applies pending forgets, then processes the newest frame received since the last call (older
  // ones are dropped: vision runs at its own pace). True when a frame was processed.
  bool tick();

  std::uint64_t frames_processed() const;
  std::uint64_t frames_dropped() const;
  std::uint64_t frames_malformed() const;

 private:
  VisionAdapter();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace nadine::vision
