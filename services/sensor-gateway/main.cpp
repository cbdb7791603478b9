// sensor-gateway: publishes what the robot's camera and microphone (or files standing in for them)
// deliver. A missing or unplugged device is logged and retried by the sources, never a crash.
#include <cctype>
#include <thread>

#include "nadine/audio/audio_capture.h"
#include "nadine/audio/audio_source.h"
#include "nadine/audio/speaker_echo.h"
#include "nadine/common/log.h"
#include "nadine/dds/service_node.h"
#include "nadine/video/video_source.h"

namespace {


}  // namespace

int main(int argc, char** argv) {
  return nadine::dds::run_service(argc, argv, "sensor-gateway", [](nadine::dds::ServiceContext& ctx) {
    namespace ndds = nadine::dds;
    nadine::ConfigNode sensors = ctx.config().child("sensors");
    nadine::ConfigNode video_node = sensors.child("video");
    bool video_enabled = false;
    video_node.get("enabled", video_enabled);
    const nadine::video::VideoFeedConfig video_config = nadine::video::read_video_feed_config(video_node);
    nadine::ConfigNode audio_node = sensors.child("audio");
    bool audio_enabled = false;
    audio_node.get("enabled", audio_enabled);
    const nadine::audio::AudioSourceConfig audio_config = nadine::audio::read_audio_source_config(audio_node);
    sensors.finish();

    const nadine::Clock& clock = nadine::SystemClock::instance();
    std::unique_ptr<nadine::video::VideoFeed> feed;
    auto frames = ndds::Publisher<nadine::VideoFrame>::create(ctx.participant(), ndds::topics::kVideoFrame).value();
    if (video_enabled) {
      auto source = nadine::video::make_source(video_config, clock);
      if (!source) throw nadine::ConfigError("sensors.video: " + source.error().message);
      feed = std::make_unique<nadine::video::VideoFeed>(video_config, std::move(source).value(), clock);
      nadine::log::info("video: {} as camera {}", feed->source().describe(), video_config.camera_id);
    }
    auto chunks = ndds::Publisher<nadine::AudioChunk>::create(ctx.participant(), ndds::topics::kAudioChunk).value();
    // sensors.audio.echo: the robot's own voice (speech/audio_out) mixed into the microphone, as a
    // room would, so file sources test that the robot does not hear itself.
    std::unique_ptr<nadine::audio::SpeakerEcho> echo;
    std::unique_ptr<ndds::Subscriber<nadine::AudioChunk>> voice;
    if (audio_enabled && audio_config.echo.enabled) {
      echo = std::make_unique<nadine::audio::SpeakerEcho>(audio_config.echo);
      voice = ndds::Subscriber<nadine::AudioChunk>::create(
                  ctx.participant(), ndds::topics::kAudioOut,
                  [&echo](const nadine::AudioChunk& c) {
                    echo->add_playback(c.stamp(), c.sample_rate(), c.channels(), c.samples());
                  })
                  .value();
      nadine::log::info("audio: the robot's voice is mixed in at gain {} after {} ms", audio_config.echo.gain,
                        audio_config.echo.delay_ms);
    }
    std::unique_ptr<nadine::audio::AudioCapture> capture;  // after echo: its thread ends before echo goes
    if (audio_enabled) {
      auto source = nadine::audio::make_audio_source(audio_config, clock, nadine::audio::sleep_on_system_clock());
      if (!source) throw nadine::ConfigError("sensors.audio: " + source.error().message);
      nadine::log::info("audio: {}", (*source)->describe());
      capture = std::make_unique<nadine::audio::AudioCapture>(
          std::move(source).value(), std::chrono::milliseconds(audio_config.retry_ms), [&](nadine::audio::AudioChunk&& c) {
            if (echo) echo->mix_into(c);
            nadine::AudioChunk out;
            out.mic_id(c.mic_id);
            out.seq(static_cast<uint32_t>(c.seq));
            out.stamp(c.stamp);
            out.sample_rate(c.sample_rate);
            out.channels(c.channels);
            out.samples(std::move(c.samples));
            chunks->write(out);
          });
    }
    ctx.activate();
    if (capture) capture->start();
    const std::uint16_t camera = video_config.camera_id;
    bool video_ended = false;
    ctx.spin(
        [&] {
          if (!feed || video_ended) return;
          auto poll = feed->poll();
          if (!poll) {
            nadine::log::warn("video: {}", poll.error().message);
            return;
          }
          if (poll->ended) {
            video_ended = true;
            nadine::log::info("video: the source ended after {} frames", feed->frames_out());
          }
          if (!poll->frame) return;
          const auto& f = *poll->frame;
          nadine::VideoFrame out;
          out.camera_id(camera);
          out.seq(static_cast<uint32_t>(f.seq));
          out.stamp(f.stamp);
          out.width(static_cast<uint32_t>(f.width));
          out.height(static_cast<uint32_t>(f.height));
          out.encoding(nadine::video::to_string(f.encoding));
          out.data(f.data);
          frames->write(out);
        },
        std::chrono::milliseconds(5));
    if (capture) capture->stop();
    if (echo) {
      const auto s = echo->stats();
      nadine::log::info("audio echo: {} voice chunks, {} microphone chunks with voice, {} late frames, {} clipped",
                        s.playback_chunks, s.mixed_chunks, s.late_frames, s.clipped_samples);
    }
    return 0;
  });
}
