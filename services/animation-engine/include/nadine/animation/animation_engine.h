#pragma once
// The animation engine: speech (espeak-ng PCM + visemes), lip sync, facial expression, gestures,
// gaze and idle life on one timeline, ticked at a fixed rate by the caller. Inputs arrive through
// on_*() from any thread and take effect at the next tick, so a run under a manual clock is
// deterministic; tick(now) returns the frame, the audio chunks due by now (+ prebuffer) and the
// speech events. The DDS adapter only converts messages.
#include <nadine/common/clock.h>
#include <nadine/common/result.h>

#include <cstdint>
#include <deque>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "nadine/animation/animation_config.h"
#include "nadine/animation/expression.h"
#include "nadine/animation/gaze.h"
#include "nadine/animation/gesture.h"
#include "nadine/animation/idle.h"
#include "nadine/animation/lip_sync.h"
#include "nadine/realtime/pi_mutex.h"
#include "nadine/animation/rig.h"
#include "nadine/animation/speech_synthesizer.h"
#include "nadine/animation/timeline.h"

namespace nadine::animation {

// dialogue/robot_response, as the engine needs it.
struct ResponseSegment {
  std::string response_id;
  std::uint32_t segment_index = 0;
  bool is_last_segment = true;
  std::string text;
  std::string category;  // interaction category: greeting, farewell, question, compliment, ...
  std::string gesture;   // an explicit clip name, when the agent names one
  std::string appraisal_emotion;
  float appraisal_intensity = 0.0f;
};

// perception/user_state.
struct UserUpdate {
  std::string user_id;
  bool present = false;
  bool is_active_user = false;
  float bearing_deg = 0.0f;
  float elevation_deg = 0.0f;
};

struct AudioChunk {
  std::string response_id;
  std::uint32_t seq = 0;   // per engine, monotonic
  Nanos stamp = 0;         // when its first sample is to be played (engine clock)
  int sample_rate = 22050;
  std::vector<std::int16_t> samples;
};

enum class SpeechState : std::uint8_t { kStarted, kViseme, kFinished, kInterrupted };
const char* speech_state_name(SpeechState state);

struct SpeechEvent {
  std::string response_id;
  std::uint32_t segment_index = 0;
  bool is_last_segment = false;
  SpeechState state = SpeechState::kStarted;
  std::string text;     // started: the segment's text
  std::string viseme;   // viseme: Meta name of the new viseme
  int sapi_id = 0;
  Nanos stamp = 0;      // audio time of the event (started = first sample, viseme = onset)
  Nanos audio_offset_ns = 0;  // where in the response's audio the event falls
};

struct Frame {
  std::uint32_t seq = 0;
  Nanos stamp = 0;
  std::vector<float> values;           // indexed like rig().channels
  Viseme viseme = Viseme::kSil;        // the lip-sync layer's viseme at this frame
};

// What the body does while the agent thinks, for the dashboard and the spy (animation/body_event).
struct BodyEvent {
  std::string kind;     // thinking (gaze aversion begins) | backchannel (a nod: the answer is late) | thinking_end
  std::string detail;   // thinking: where the eyes go; backchannel: the clip; thinking_end: what ended it
  double elapsed_ms = 0;  // since thinking began
  Nanos stamp = 0;
};

// A question ("where do you live", "... ?") gets no nod while the answer is found: a nod says
// "I heard what you told me".
bool looks_like_question(const std::string& text);

struct TickResult {
  Frame frame;
  std::vector<AudioChunk> audio;
  std::vector<SpeechEvent> events;
  std::vector<BodyEvent> body;
};

class AnimationEngine {
 public:
  // Builds an engine from loaded parts. The synthesizer is required.
  static Result<std::unique_ptr<AnimationEngine>> create(AnimationConfig config, Rig rig, GestureLibrary gestures,
                                                         std::unique_ptr<SpeechSynthesizer> synthesizer);
  // Loads the rig and gesture files (paths relative to `root`) and starts espeak-ng.
  static Result<std::unique_ptr<AnimationEngine>> create_from_files(AnimationConfig config,
                                                                    const std::filesystem::path& root);

  // Synthesises the segment at once (outside the engine lock; espeak runs 100× real time) and
  // queues it; it starts at the next tick, right after the segments before it.
  Status on_response_segment(const ResponseSegment& segment);
  void on_affect(const AffectInput& affect);
  void on_user(const UserUpdate& user);
  void on_user_gone(const std::string& user_id);
  void on_agent_status(AgentState state);
  // The user's confirmed utterance (perception/utterance final): statement or question.
  void on_user_utterance(const std::string& text);
  // Barge-in: speech and lips fade out (within speech.interrupt_fade_ms and lip_sync.interrupt_fade_ms).
  void interrupt();
  // The audio sink reports the real playback start of a response: re-anchor its visemes.
  void on_playback_started(const std::string& response_id, Nanos stamp);

  TickResult tick(Nanos now);
  // Same, reusing `out`'s storage (no allocation once warmed up, for the real-time loop).
  void tick(Nanos now, TickResult& out);

  const Rig& rig() const { return rig_; }
  const GestureLibrary& gestures() const { return gestures_; }
  const AnimationConfig& config() const { return config_; }
  Nanos tick_period() const { return kNanosPerSecond / config_.tick_hz; }
  // The prosody the next segment would be spoken with (after the mood nudge).
  Prosody current_prosody() const;
  bool speaking() const;

 private:
  struct Utterance {
    ResponseSegment segment;
    SynthesizedSpeech speech;
    std::shared_ptr<const VisemeTimeline> timeline;
    std::vector<double> word_onsets_ms;
    Nanos anchor = 0;            // first sample's play time
    Nanos response_offset = 0;   // audio of the same response before this segment
    std::size_t next_sample = 0; // audio handed out so far
    bool started = false;        // started event sent
    bool on_lips = false;
    double gain_from = 1.0;      // fade-out ramp after an interrupt
    Nanos fade_start = -1, fade_end = -1;
  };

  AnimationEngine(AnimationConfig config, Rig rig, GestureLibrary gestures, std::unique_ptr<SpeechSynthesizer> synthesizer);
  Prosody prosody_for_mood_locked() const;
  void apply_inputs_locked(Nanos now);
  void interrupt_locked(Nanos now, std::vector<SpeechEvent>& events);
  void schedule_locked(Nanos now, std::vector<SpeechEvent>& events);
  void advance_speech_locked(Nanos now, TickResult& out);
  void start_gesture_locked(const Utterance& u, Nanos now);
  GazeTarget gaze_target_locked() const;
  Nanos utterance_end(const Utterance& u) const;

  AnimationConfig config_;
  Rig rig_;
  GestureLibrary gestures_;
  std::unique_ptr<SpeechSynthesizer> synthesizer_;
  Timeline timeline_;
  LipSync lip_sync_;
  Expression expression_;
  GesturePlayer gesture_player_;
  Gaze gaze_;
  Idle idle_;

  mutable realtime::PiMutex mutex_;
  // Inputs waiting for the next tick.
  std::deque<Utterance> incoming_;
  std::optional<AffectInput> pending_affect_;
  std::optional<AgentState> pending_status_;
  bool pending_interrupt_ = false;
  std::vector<std::pair<std::string, Nanos>> pending_reanchor_;
  std::map<std::string, UserUpdate> users_;
  std::string last_user_;
  // State.
  AffectInput affect_;
  AgentState agent_state_ = AgentState::kIdle;
  std::deque<Utterance> scheduled_;
  std::string last_response_id_;
  Nanos response_audio_ns_ = 0;
  Viseme last_viseme_ = Viseme::kSil;
  std::uint32_t frame_seq_ = 0;
  std::uint32_t chunk_seq_ = 0;
  Nanos last_tick_ = -1;
  // Thinking.
  std::optional<std::string> pending_user_text_;
  bool last_user_statement_ = true;
  Nanos thinking_since_ = -1;
  Nanos backchannel_due_ = -1;
  std::vector<BodyEvent> body_events_;
};

}  // namespace nadine::animation
