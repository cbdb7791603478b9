// asr-bridge: sensor/audio_chunk + speech/robot_speech + perception/faces|user_state in,
// perception/voice_activity + perception/utterance out (see README.md).
#include <poll.h>
#include <unistd.h>

#include <iostream>
#include <string>
#include <thread>

#include "asr_adapter.h"
#include "nadine/common/lifecycle.h"
#include "nadine/common/log.h"
#include "nadine/dds/service_node.h"

int main(int argc, char** argv) {
  return nadine::dds::run_service(argc, argv, "asr-bridge", [](nadine::dds::ServiceContext& ctx) {
    using namespace nadine::asr;
    const AsrConfig config = read_asr_config(ctx.config().child("asr"));  // ConfigError -> exit 2
    nadine::log::info("backend {}, vad {}, end of turn {}{}, self-voice gate {}, echo cancellation {}, "
                      "direction {} (d = {} m)",
                      config.backend, config.vad,
                      config.end_of_turn.mode == "adaptive"
                          ? fmt::format("adaptive ({}-{} ms)", config.end_of_turn.complete_silence_ms,
                                        config.end_of_turn.incomplete_silence_ms)
                          : fmt::format("after {} ms", config.endpoint.end_silence_ms),
                      config.end_of_turn.speculative ? ", speculative" : "",
                      config.self_voice.enabled ? "on" : "off",
                      echo_cancellation_wanted(config.echo_cancel)
                          ? fmt::format("on ({} suppression, barge-in +{} dB)", config.echo_cancel.suppression,
                                        config.self_voice.barge_in_margin_db)
                          : std::string(echo_cancellation_available() ? "off" : "off (not built)"),
                      config.direction.enabled ? "on" : "off", config.direction.mic_spacing_m);
    if (config.backend == "http") nadine::log::info("http asr at {}", transcription_endpoint(config.http.url));
    // Utterance ids stay unique across restarts: start time and pid.
    const std::string prefix = fmt::format("asr-{:x}-{}", nadine::wall_clock_now() / 1'000'000, ::getpid());
    auto pipeline = AsrPipeline::create(config, prefix);
    if (!pipeline) {
      nadine::log::error("cannot start: {}", pipeline.error().describe());
      return 1;
    }
    auto adapter = AsrAdapter::create(ctx.participant(), std::move(pipeline).value(), nadine::SystemClock::instance());
    if (!adapter) {
      nadine::log::error("cannot start: {}", adapter.error().message);
      return 1;
    }
    // The text backend takes typed lines on stdin (one utterance each).
    std::thread typing;
    if (config.backend == "text") {
      typing = std::thread([&adapter] {
        std::string line;
        while (!nadine::stop_requested()) {
          pollfd fd{STDIN_FILENO, POLLIN, 0};
          if (::poll(&fd, 1, 200) <= 0) continue;
          if (!std::getline(std::cin, line)) return;  // end of input: nothing more to type
          (*adapter)->type_text(line);
        }
      });
    }
    ctx.activate();
    (*adapter)->run_until_stopped();
    if (typing.joinable()) typing.join();
    const auto& s = (*adapter)->pipeline().stats();
    nadine::log::info("stopping: {} chunks, {} missing, {} utterances, {} discarded, {} self-voice, {} barge-in, "
                      "{} backend errors",
                      s.chunks, s.missing_chunks, s.utterances, s.discarded, s.self_voice, s.barge_in_turns,
                      s.backend_errors);
    if (auto* echo = (*adapter)->pipeline_mut().echo_canceller()) {
      const auto e = echo->stats();
      nadine::log::info("echo canceller: {} frames, {} far-end frames ({} dropped), ERLE {} (webrtc {}), {} errors",
                        e.frames, e.far_end_frames, e.dropped_far_frames,
                        e.erle_db() ? fmt::format("{:.1f} dB", *e.erle_db()) : std::string("n/a"),
                        e.webrtc_erle_db ? fmt::format("{} dB", *e.webrtc_erle_db) : std::string("n/a"), e.errors);
    }
    return 0;
  });
}
