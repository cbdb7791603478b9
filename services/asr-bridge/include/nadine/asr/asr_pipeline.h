#pragma once
// The whole of asr-bridge without DDS: audio chunks, robot-speech states, faces and user states
// in; voice-activity and utterance events out. Everything runs on the caller's thread and on
// audio time (chunk stamps), so a test drives it sample by sample with no clock at all.
//
//   chunk -> [mic filter, seq gaps] -> mono 16 kHz (resample) -> [echo canceller, fed the robot's
//   far-end audio] -> 20 ms frames -> VAD (gated, or a stricter barge-in threshold with the
//   canceller, while the robot talks) -> endpointer -> backend (streamed) -> utterance (+ attribution)
//   chunk (stereo) -> GCC-PHAT on speech frames -------------------> direction
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "nadine/asr/asr_config.h"
#include "nadine/asr/echo_canceller.h"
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
  // Finals: "confirmed". Not final: "" (a partial), "tentative" (a candidate end of turn: the text
  // so far, to start an answer on but not speak it) or "cancelled" (the person went on speaking:
  // the tentative text of this utterance id is void). A confirmed final follows every tentative
  // that was not cancelled; its text may differ (the recogniser's last pass).
  std::string turn_state;
  // Confirmed and tentative: the end-of-turn decision (silence that ends the turn, and why).
  std::uint32_t end_silence_ms = 0;
  std::string end_reason;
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
    std::uint64_t far_end_chunks = 0;  // robot audio (speech/audio_out) handed to the echo canceller
    std::uint64_t barge_in_turns = 0;  // turns opened while the robot spoke (echo canceller on)
    std::uint64_t tentatives = 0;      // tentative finals published (endpoint.speculative)
    std::uint64_t cancelled = 0;       // of those, cancelled because the person went on
    bool far_end_misaligned = false;   // align: stamps, but far-end stamps are far from the mic's (warned once)
  };

  // Builds the backend, the VAD and the echo canceller named in `config` (fails if a model is
  // missing, or echo_cancel.mode is "on" in a build without it). `id_prefix` makes utterance ids
  // unique across restarts (the adapter passes host/pid/start time).
  static Result<std::unique_ptr<AsrPipeline>> create(const AsrConfig& config, std::string id_prefix);
  // `echo` null: no echo cancellation (far-end audio is ignored, gated audio is never speech).
  // With `echo`, gated audio may be barge-in speech only while the canceller has converged and has
  // the robot's audio (align stamps: far-end play time within 1 s of the microphone's time; arrival: far-end audio
  // arrived within the last 1 s of audio); otherwise the gate works as without a canceller.
  AsrPipeline(AsrConfig config, std::unique_ptr<AsrBackend> backend, std::unique_ptr<VoiceDetector> vad,
              std::string id_prefix, std::unique_ptr<EchoCanceller> echo = nullptr);
  ~AsrPipeline();

  std::vector<AsrEvent> on_audio(const audio::AudioChunk& chunk);
  std::vector<AsrEvent> on_robot_speech(RobotSpeechState state);
  // The robot's voice as played (speech/audio_out): queued for the echo canceller, in arrival
  // order relative to on_audio (see echo_canceller.h). Ignored without a canceller.
  void on_far_end(const audio::AudioChunk& chunk);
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
  // Null when echo cancellation is off.
  EchoCanceller* echo_canceller() { return echo_.get(); }

 private:
  void restart_stream(const audio::AudioChunk& chunk);
  void on_frame(const float* frame, std::size_t count, Nanos stamp, bool speech, std::vector<AsrEvent>& out);
  // Gated frame with the canceller on: speech only when the VAD says so on the cleaned signal and
  // it is `barge_in_margin_db` above what would make it speech outside the gate.
  bool barge_in_speech(const float* frame, std::size_t count);
  // The canceller has the robot's audio to work with (far-end audio arrived recently).
  bool cancelling_now() const;
  void finish_utterance(bool discarded, std::vector<AsrEvent>& out);
  // At `decide_after_ms` of silence: reads the cues, sets the silence that ends this pause, and
  // (speculative) publishes a tentative final.
  void decide_pause(std::vector<AsrEvent>& out);
  UtteranceEvent transcript_event(const std::string& text, Nanos end);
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
  std::unique_ptr<EchoCanceller> echo_;
  EnergyVad level_;                // noise floor of the cleaned signal, learnt outside the gate only
  Nanos far_seen_at_ = 0;          // audio time at which far-end audio last arrived (align: arrival)
  Stats stats_;

  int mic_id_ = -1;                // -1 until the first chunk when not configured
  bool have_stream_ = false;
  std::uint64_t last_seq_ = 0;
  audio::AudioFormat format_;
  Nanos origin_ = 0;               // stamp of 16 kHz sample 0
  std::uint64_t samples_out_ = 0;  // 16 kHz samples framed so far
  std::vector<float> mono_, resampled_, pending_;
  std::vector<float> uncleaned_;   // 16 kHz audio waiting for a whole 10 ms echo-canceller frame
  Nanos audio_now_ = 0;
  Nanos quiet_ = 0;                // silence before any turn (resets the direction sum)

  std::uint64_t counter_ = 0;
  std::string utterance_id_;
  bool backend_ok_ = false;        // the current utterance reached the backend
  Nanos next_partial_ = 0;
  std::string last_partial_;

  PitchTracker pitch_;
  SpeakingRate rate_;
  bool decided_ = false;           // this pause's end-of-turn decision is made
  bool tentative_open_ = false;    // a tentative final is out, not yet confirmed or cancelled
  EndOfTurnDecision decision_;
};

}  // namespace nadine::asr
