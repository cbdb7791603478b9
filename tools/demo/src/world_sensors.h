#pragma once
// The demo's world at the sensor boundary: what the robot's camera sees and its microphone hears.
// The camera shows the visitor standing in front of the robot (a face from Debian's sample
// images on a plain wall) as JPEG frames on sensor/video_frame; the microphone carries a quiet
// room with the visitor's sentences (spoken by flite) as 20 ms chunks on sensor/audio_chunk, paced
// in real time. These are the topics sensor-gateway publishes from a real camera and microphone,
// so vision and asr-bridge do their whole work on them.
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "nadine/audio/speaker_echo.h"
#include "nadine/common/result.h"
#include "nadine/dds/endpoint.h"

namespace cv {
class Mat;
}

namespace nadine::demo {

struct FaceImage {
  std::string image;           // path of a Debian sample image
  std::vector<int> crop;       // x, y, width, height in the image; empty: the whole image
  double scale = 1.0;          // applied after cropping
};

// Publishes a 640x480 scene at `fps`: a wall, and the person shown (if any) in the middle.
class WorldCamera {
 public:
  static Result<std::unique_ptr<WorldCamera>> create(std::shared_ptr<dds::Participant> participant, double fps = 10);
  ~WorldCamera();
  // Loads and caches the face; an unreadable image or a crop outside it is an error.
  Status show(const FaceImage& face);
  void show_nobody();

 private:
  WorldCamera() = default;
  void run(double fps);

  std::unique_ptr<dds::Publisher<nadine::VideoFrame>> frames_;
  std::mutex mutex_;
  std::shared_ptr<const std::vector<std::uint8_t>> jpeg_;  // the current scene, encoded once
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

// Publishes 16 kHz mono 20 ms chunks continuously: a faint seeded noise floor, with speech mixed
// in when `say` queues it, and the robot's own voice (speech/audio_out) as the room brings it back
// to the microphone (`echo_gain`, 30 ms later; 0 = none), as sensor-gateway's simulated room does.
class WorldMicrophone {
 public:
  static constexpr int kSampleRate = 16000;
  static Result<std::unique_ptr<WorldMicrophone>> create(std::shared_ptr<dds::Participant> participant,
                                                         double echo_gain = 0.5);
  ~WorldMicrophone();
  // Renders `text` with flite's `voice` (slt, rms, awb, kal16, ...) into `work_dir` and queues it.
  // Returns the speech's duration in seconds.
  Result<double> say(const std::string& text, const std::string& voice, const std::string& work_dir);
  // Blocks until everything queued has gone out.
  void wait_until_quiet();
  // Monotonic time at which the first sample of the last `say` went out (0 before it did).
  std::int64_t last_line_started() const;

 private:
  WorldMicrophone() = default;
  void run();

  std::unique_ptr<dds::Publisher<nadine::AudioChunk>> chunks_;
  std::unique_ptr<audio::SpeakerEcho> echo_;
  std::unique_ptr<dds::Subscriber<nadine::AudioChunk>> robot_voice_;
  mutable std::mutex mutex_;
  std::condition_variable drained_;
  std::deque<std::int16_t> pending_;
  std::size_t line_lead_left_ = 0;   // samples of the queued line before its speech begins
  std::int64_t line_started_ = 0;
  int rendered_ = 0;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace nadine::demo
