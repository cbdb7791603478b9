#pragma once
// The whole of asr-bridge without DDS: audio chunks, robot-speech states, faces and user states
// in; voice-activity and utterance events out. Everything runs on the caller's thread and on
// audio time (chunk stamps), so a test drives it sample by sample with no clock at all.
//
//   chunk -> [mic filter, seq gaps] -> mono 16 kHz (resample) -> 20 ms frames -> VAD (gated while
//   the robot talks) -> endpointer -> backend (streamed)        -> utterance (+ attribution)
//   chunk (stereo) -> GCC-PHAT on speech frames -------------------> direction
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "nadine/asr/asr_config.h"
#include "nadine/asr/resampler.h"
#include "nadine/audio/audio_chunk.h"

namespace nadine::asr {

struct VoiceActivityEvent {
  std::uint16_t mic_id = 0;
  bool speaking = false;
  Nanos stamp = 0;  // speaking: first speech frame; silent: end of the last speech frame
  std::optional<double> direction_deg;
};

struct UtteranceEvent {
  std::string utterance_id;
  std::string user_id;
  std::string text;
  double confidence = 0;
  Nanos start = 0;  // first speech frame
  Nanos end = 0;    // end of the last speech frame
  std::optional<double> direction_deg;
  bool is_final = true;  // false: a partial transcript, superseded by the final one with the same id
  std::uint16_t mic_id = 0;
  std::string backend;
  std::string attribution;  // why this user_id (for logs)
};

using AsrEvent = std::variant<VoiceActivityEvent, UtteranceEvent>;

class AsrPipeline {
 public:
  struct Stats {
    std::uint64_t chunks = 0;
    std::uint64_t missing_chunks = 0;  // seq gaps (counted, never filled in)
    std::uint64_t foreign_chunks = 0;  // from other microphones
    std::uint64_t malformed_chunks = 0;
    std::uint64_t gated_chunks = 0;    // heard while the robot spoke
    std::uint64_t utterances = 0;      // final utterances with text
    std::uint64_t discarded = 0;       // too short to be speech
    std::uint64_t empty = 0;           // the recogniser heard no words
    std::uint64_t self_voice = 0;      // turns dropped because they were the robot's voice
    std::uint64_t backend_errors = 0;
    std::uint64_t gate_expired = 0;    // "finished" never came; the gate reopened by itself
  };

  // Builds the backend and the VAD named in `config` (fails if a model is missing). `id_prefix`
  // makes utterance ids unique across restarts (the adapter passes host/pid/start time).
  static Result<std::unique_ptr<AsrPipeline>> create(const AsrConfig& config, std::string id_prefix);
  AsrPipeline(AsrConfig config, std::unique_ptr<AsrBackend> backend, std::unique_ptr<VoiceDetector> vad,
              std::string id_prefix);
  ~AsrPipeline();

  std::vector<AsrEvent> on_audio(const audio::AudioChunk& chunk);
  std::vector<AsrEvent> on_robot_speech(RobotSpeechState state);
  void on_faces(std::vector<FaceBearing> faces);
  void on_user_state(const std::string& user_id, bool present, bool is_active_user);
  // Typed input (the "text" backend, a chat window): a final utterance at once.
  std::vector<AsrEvent> on_typed_text(const std::string& text, const std::string& user_id = "");
  // End of the stream: finishes a turn still open.
  std::vector<AsrEvent> flush();

  const Stats& stats() const { return stats_; }
  Nanos audio_time() const { return audio_now_; }
  bool in_utterance() const;
  const AsrConfig& config() const { return config_; }
  const AsrBackend& backend() const { return *backend_; }
  const VoiceDetector& vad() const { return *vad_; }

 private:
  void restart_stream(const audio::AudioChunk& chunk);
  void on_frame(const float* frame, std::size_t count, Nanos stamp, bool speech, std::vector<AsrEvent>& out);
  void finish_utterance(bool discarded, std::vector<AsrEvent>& out);
  std::string next_utterance_id();

  AsrConfig config_;
  std::unique_ptr<AsrBackend> backend_;
  std::unique_ptr<VoiceDetector> vad_;
  std::string id_prefix_;
  Endpointer endpointer_;
  SelfVoiceGate gate_;
  SpeakerAttribution attribution_;
  std::unique_ptr<Resampler> resampler_;
  std::unique_ptr<GccPhat> gcc_;
  Stats stats_;

  int mic_id_ = -1;                // -1 until the first chunk when not configured
  bool have_stream_ = false;
  std::uint64_t last_seq_ = 0;
  audio::AudioFormat format_;
  Nanos origin_ = 0;               // stamp of 16 kHz sample 0
  std::uint64_t samples_out_ = 0;  // 16 kHz samples framed so far
  std::vector<float> mono_, resampled_, pending_;
  Nanos audio_now_ = 0;
  Nanos quiet_ = 0;                // silence before any turn (resets the direction sum)

  std::uint64_t counter_ = 0;
  std::string utterance_id_;
  bool backend_ok_ = false;        // the current utterance reached the backend
  Nanos next_partial_ = 0;
  std::string last_partial_;
};

}  // namespace nadine::asr
