#include "nadine/animation/animation_engine.h"

#include <nadine/common/log.h>

#include <algorithm>
#include <cmath>

namespace nadine::animation {
namespace {

// Independent seeds per component from one configured seed (splitmix64 steps).
std::uint64_t derive_seed(std::uint64_t seed, std::uint64_t stream) {
  std::uint64_t z = seed + 0x9e3779b97f4a7c15ULL * (stream + 1);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

bool is_blank(const std::string& text) {
  return std::all_of(text.begin(), text.end(), [](unsigned char c) { return std::isspace(c) != 0; });
}

}  // namespace

const char* speech_state_name(SpeechState state) {
  switch (state) {
    case SpeechState::kStarted: return "started";
    case SpeechState::kViseme: return "viseme";
    case SpeechState::kFinished: return "finished";
    case SpeechState::kInterrupted: return "interrupted";
  }
  return "?";
}

AnimationEngine::AnimationEngine(AnimationConfig config, Rig rig, GestureLibrary gestures,
                                 std::unique_ptr<SpeechSynthesizer> synthesizer)
    : config_(std::move(config)),
      rig_(std::move(rig)),
      gestures_(std::move(gestures)),
      synthesizer_(std::move(synthesizer)),
      timeline_(rig_),
      lip_sync_(rig_, config_.lip_sync),
      expression_(rig_, config_.expression),
      gesture_player_(rig_, gestures_, config_.gestures, derive_seed(config_.seed, 1)),
      gaze_(rig_, config_.gaze, derive_seed(config_.seed, 2)),
      idle_(rig_, config_.idle, derive_seed(config_.seed, 3)) {}

Result<std::unique_ptr<AnimationEngine>> AnimationEngine::create(AnimationConfig config, Rig rig, GestureLibrary gestures,
                                                                 std::unique_ptr<SpeechSynthesizer> synthesizer) {
  if (!synthesizer) return make_error(ErrorCode::kInvalidArgument, "animation engine needs a speech synthesizer");
  if (rig.channels.empty()) return make_error(ErrorCode::kInvalidArgument, "the rig has no channels");
  return std::unique_ptr<AnimationEngine>(
      new AnimationEngine(std::move(config), std::move(rig), std::move(gestures), std::move(synthesizer)));
}

Result<std::unique_ptr<AnimationEngine>> AnimationEngine::create_from_files(AnimationConfig config,
                                                                            const std::filesystem::path& root) {
  auto resolve = [&](const std::string& p) {
    std::filesystem::path path(p);
    return path.is_absolute() ? path : root / path;
  };
  Rig rig;
  GestureLibrary gestures;
  try {
    rig = load_rig_file(resolve(config.rig_file));
    if (!config.gestures_dir.empty()) gestures = GestureLibrary::load_dir(resolve(config.gestures_dir), rig);
  } catch (const ConfigError& e) {
    return make_error(ErrorCode::kInvalidArgument, e.what());
  }
  auto synth = EspeakSynthesizer::create(config.speech.espeak_data_path);
  if (!synth) return synth.error();
  return create(std::move(config), std::move(rig), std::move(gestures), std::move(synth).value());
}

Prosody AnimationEngine::prosody_for_mood_locked() const {
  // The mood that will be current when a segment queued now is spoken.
  const Pad mood = pending_affect_ ? pending_affect_->mood : affect_.mood;
  Prosody p = config_.speech.prosody;
  const double arousal = std::isfinite(mood.arousal) ? std::clamp(static_cast<double>(mood.arousal), -1.0, 1.0) : 0.0;
  const double pleasure = std::isfinite(mood.pleasure) ? std::clamp(static_cast<double>(mood.pleasure), -1.0, 1.0) : 0.0;
  p.rate_wpm = static_cast<int>(std::lround(std::clamp(p.rate_wpm * (1.0 + config_.speech.rate_arousal_gain * arousal), 80.0, 450.0)));
  p.pitch = static_cast<int>(std::lround(std::clamp(
      p.pitch + config_.speech.pitch_arousal_gain * arousal + config_.speech.pitch_pleasure_gain * pleasure, 0.0, 100.0)));
  return p;
}

Prosody AnimationEngine::current_prosody() const {
  std::lock_guard<realtime::PiMutex> lock(mutex_);
  return prosody_for_mood_locked();
}

bool AnimationEngine::speaking() const {
  std::lock_guard<realtime::PiMutex> lock(mutex_);
  return !scheduled_.empty() || !incoming_.empty();
}

Status AnimationEngine::on_response_segment(const ResponseSegment& segment) {
  if (segment.text.size() > static_cast<std::size_t>(config_.speech.max_text_chars)) {
    return make_error(ErrorCode::kInvalidArgument, "segment text has " + std::to_string(segment.text.size()) +
                                                       " characters, more than speech.max_text_chars = " +
                                                       std::to_string(config_.speech.max_text_chars));
  }
  Prosody prosody;
  {
    std::lock_guard<realtime::PiMutex> lock(mutex_);
    prosody = prosody_for_mood_locked();
  }
  Utterance u;
  u.segment = segment;
  if (!is_blank(segment.text)) {
    const bool ssml = segment.text.rfind("<speak", 0) == 0;
    auto speech = synthesizer_->synthesize(segment.text, prosody, ssml);
    if (!speech) return speech.error();
    u.speech = std::move(speech).value();
  }
  u.timeline = std::make_shared<VisemeTimeline>(build_viseme_timeline(u.speech.phonemes, u.speech.duration_ms()));
  for (const auto& w : u.speech.words) u.word_onsets_ms.push_back(w.start_ms);
  std::lock_guard<realtime::PiMutex> lock(mutex_);
  incoming_.push_back(std::move(u));
  return {};
}

void AnimationEngine::on_affect(const AffectInput& affect) {
  // Broken numbers from the wire read as neutral: a NaN would otherwise stick in the filters.
  auto finite = [](float v, float lo, float hi) { return std::isfinite(v) ? std::clamp(v, lo, hi) : 0.0f; };
  AffectInput clean = affect;
  clean.intensity = finite(affect.intensity, 0.0f, 1.0f);
  clean.mood = Pad{finite(affect.mood.pleasure, -1.0f, 1.0f), finite(affect.mood.arousal, -1.0f, 1.0f),
                   finite(affect.mood.dominance, -1.0f, 1.0f)};
  std::lock_guard<realtime::PiMutex> lock(mutex_);
  pending_affect_ = clean;
}

void AnimationEngine::on_user(const UserUpdate& user) {
  std::lock_guard<realtime::PiMutex> lock(mutex_);
  if (!user.present) {
    users_.erase(user.user_id);
    return;
  }
  UserUpdate u = user;
  if (!std::isfinite(u.bearing_deg)) u.bearing_deg = 0.0f;
  if (!std::isfinite(u.elevation_deg)) u.elevation_deg = 0.0f;
  u.bearing_deg = std::clamp(u.bearing_deg, -180.0f, 180.0f);
  u.elevation_deg = std::clamp(u.elevation_deg, -90.0f, 90.0f);
  users_[u.user_id] = u;
  last_user_ = u.user_id;
}

void AnimationEngine::on_user_gone(const std::string& user_id) {
  std::lock_guard<realtime::PiMutex> lock(mutex_);
  users_.erase(user_id);
}

void AnimationEngine::on_agent_status(AgentState state) {
  std::lock_guard<realtime::PiMutex> lock(mutex_);
  pending_status_ = state;
}

void AnimationEngine::on_user_utterance(const std::string& text) {
  std::lock_guard<realtime::PiMutex> lock(mutex_);
  pending_user_text_ = text;
}

namespace {
const char* agent_state_name(AgentState s) {
  switch (s) {
    case AgentState::kIdle: return "idle";
    case AgentState::kListening: return "listening";
    case AgentState::kThinking: return "thinking";
    case AgentState::kSpeaking: return "speaking";
  }
  return "idle";
}
}  // namespace

bool looks_like_question(const std::string& text) {
  const auto last = text.find_last_not_of(" \t\r\n");
  if (last == std::string::npos) return false;
  if (text[last] == '?') return true;
  std::string first;
  for (char ch : text) {
    const auto c = static_cast<unsigned char>(ch);
    if (std::isalpha(c) || c == '\'') {
      first += static_cast<char>(std::tolower(c));
    } else if (!first.empty()) {
      break;
    }
  }
  static const char* const openers[] = {"what", "who", "whom", "whose", "where", "when", "why", "how", "which",
                                        "is", "are", "was", "were", "do", "does", "did", "can", "could", "will",
                                        "would", "should", "shall", "have", "has", "may", "might", "am"};
  return std::any_of(std::begin(openers), std::end(openers), [&](const char* w) { return first == w; });
}

void AnimationEngine::interrupt() {
  std::lock_guard<realtime::PiMutex> lock(mutex_);
  pending_interrupt_ = true;
}

void AnimationEngine::on_playback_started(const std::string& response_id, Nanos stamp) {
  std::lock_guard<realtime::PiMutex> lock(mutex_);
  pending_reanchor_.emplace_back(response_id, stamp);
}

GazeTarget AnimationEngine::gaze_target_locked() const {
  const UserUpdate* chosen = nullptr;
  for (const auto& [id, u] : users_) {
    if (u.is_active_user) chosen = &u;
  }
  if (!chosen) {
    const auto it = users_.find(last_user_);
    if (it != users_.end()) chosen = &it->second;
  }
  if (!chosen && !users_.empty()) chosen = &users_.begin()->second;
  GazeTarget t;
  if (chosen) {
    t.present = true;
    t.bearing_deg = chosen->bearing_deg;
    t.elevation_deg = chosen->elevation_deg;
  }
  return t;
}

Nanos AnimationEngine::utterance_end(const Utterance& u) const {
  return u.anchor + static_cast<Nanos>(u.speech.duration_ms() * 1e6);
}

void AnimationEngine::interrupt_locked(Nanos now, std::vector<SpeechEvent>& events) {
  std::string reported;
  for (auto& u : scheduled_) {
    if (u.started && u.segment.response_id != reported) {
      SpeechEvent ev;
      ev.response_id = u.segment.response_id;
      ev.segment_index = u.segment.segment_index;
      ev.is_last_segment = u.segment.is_last_segment;
      ev.state = SpeechState::kInterrupted;
      ev.stamp = now;
      ev.audio_offset_ns = u.response_offset + std::max<Nanos>(0, now - u.anchor);
      events.push_back(ev);
      reported = u.segment.response_id;
    }
  }
  // The utterance being heard fades out; the rest is dropped.
  while (!scheduled_.empty() && !scheduled_.front().started) scheduled_.pop_front();
  if (!scheduled_.empty()) {
    Utterance current = std::move(scheduled_.front());
    scheduled_.clear();
    const Nanos fade = static_cast<Nanos>(config_.speech.interrupt_fade_ms * 1e6);
    const Nanos handed_out = current.anchor + static_cast<Nanos>(1e9 * static_cast<double>(current.next_sample) / current.speech.sample_rate);
    current.fade_start = std::max(handed_out, now);
    current.fade_end = now + fade;
    if (current.fade_end > current.fade_start) {
      current.segment.is_last_segment = true;
      scheduled_.push_back(std::move(current));
    }
  }
  lip_sync_.interrupt(now);
}

void AnimationEngine::apply_inputs_locked(Nanos now) {
  if (pending_affect_) {
    affect_ = *pending_affect_;
    pending_affect_.reset();
    expression_.set_affect(affect_, now);
    idle_.set_arousal(affect_.mood.arousal);
  }
  if (pending_user_text_) {
    last_user_statement_ = !looks_like_question(*pending_user_text_);
    pending_user_text_.reset();
  }
  if (pending_status_) {
    const AgentState previous = agent_state_;
    agent_state_ = *pending_status_;
    pending_status_.reset();
    gaze_.set_agent_state(agent_state_);
    const bool speaking_now = std::any_of(scheduled_.begin(), scheduled_.end(), [](const Utterance& u) { return u.started && u.fade_end < 0; });
    if (config_.speech.interrupt_on_listening && agent_state_ == AgentState::kListening &&
        previous != AgentState::kListening && speaking_now) {
      pending_interrupt_ = true;
    }
    if (agent_state_ == AgentState::kThinking && previous != AgentState::kThinking) {
      if (const auto* clip = gesture_player_.choose("thinking", "", now)) {
        gesture_player_.play(*clip, now, 1.0, affect_.intensity, affect_.mood.arousal);
      }
      thinking_since_ = now;
      const bool nod = last_user_statement_ && config_.thinking.backchannel_after_ms > 0;
      backchannel_due_ = nod ? now + static_cast<Nanos>(config_.thinking.backchannel_after_ms * 1e6) : -1;
      body_events_.push_back(BodyEvent{"thinking", "gaze aversion up/sideways", 0.0, now});
    } else if (previous == AgentState::kThinking && agent_state_ != AgentState::kThinking && thinking_since_ >= 0) {
      body_events_.push_back(BodyEvent{"thinking_end", std::string("status ") + agent_state_name(agent_state_),
                                       to_millis(now - thinking_since_), now});
      thinking_since_ = backchannel_due_ = -1;
    }
  }
  for (const auto& [response_id, stamp] : pending_reanchor_) {
    for (auto& u : scheduled_) {
      if (u.segment.response_id == response_id && u.segment.segment_index == 0) {
        const Nanos shift = stamp - u.anchor;
        for (auto& later : scheduled_) {
          if (later.segment.response_id == response_id) later.anchor += shift;
        }
        break;
      }
    }
  }
  pending_reanchor_.clear();
  gaze_.set_target(gaze_target_locked());
}

void AnimationEngine::start_gesture_locked(const Utterance& u, Nanos now) {
  const std::string category = u.segment.category;
  if (category.empty() && u.segment.gesture.empty()) return;
  const GestureClip* clip = gesture_player_.choose(category, u.segment.gesture, now);
  if (!clip) return;
  const auto align = align_stroke(clip->stroke_ms, u.word_onsets_ms, config_.gestures.min_prep_scale);
  const Nanos start = std::max(now, u.anchor + static_cast<Nanos>(align.delay_ms * 1e6));
  const float intensity = u.segment.appraisal_intensity > 0 ? u.segment.appraisal_intensity : affect_.intensity;
  gesture_player_.play(*clip, start, align.prep_scale, intensity, affect_.mood.arousal);
}

void AnimationEngine::schedule_locked(Nanos now, std::vector<SpeechEvent>& events) {
  const Nanos lead = static_cast<Nanos>(rig_.lip_lead_ms * 1e6);
  while (!incoming_.empty()) {
    Utterance u = std::move(incoming_.front());
    incoming_.pop_front();
    if (config_.speech.replace_on_new_response && !scheduled_.empty() &&
        scheduled_.back().segment.response_id != u.segment.response_id && scheduled_.back().fade_end < 0) {
      // A new response while the previous one is heard replaces it (BML REPLACE).
      interrupt_locked(now, events);
    }
    Nanos anchor = now + lead;
    if (!scheduled_.empty()) {
      const Utterance& prev = scheduled_.back();
      anchor = std::max(anchor, prev.fade_end >= 0 ? prev.fade_end : utterance_end(prev));
    }
    u.anchor = anchor;
    const bool first_of_response = u.segment.response_id != last_response_id_ || u.segment.segment_index == 0;
    if (first_of_response) {
      response_audio_ns_ = 0;
    }
    u.response_offset = response_audio_ns_;
    response_audio_ns_ += static_cast<Nanos>(u.speech.duration_ms() * 1e6);
    last_response_id_ = u.segment.response_id;
    if (first_of_response) start_gesture_locked(u, now);
    scheduled_.push_back(std::move(u));
  }
}

void AnimationEngine::advance_speech_locked(Nanos now, TickResult& out) {
  const Nanos lead = static_cast<Nanos>(rig_.lip_lead_ms * 1e6);
  const Nanos horizon = now + static_cast<Nanos>(config_.speech.prebuffer_ms * 1e6);
  for (auto& u : scheduled_) {
    const int rate = u.speech.sample_rate;
    const std::size_t per_chunk = std::max<std::size_t>(1, static_cast<std::size_t>(std::lround(rate * config_.speech.chunk_ms / 1000.0)));
    const std::size_t total = u.speech.pcm.size();
    auto sample_time = [&](std::size_t sample) { return u.anchor + static_cast<Nanos>(1e9 * static_cast<double>(sample) / rate); };
    if (!u.started && (total == 0 ? now >= u.anchor - lead : sample_time(0) <= horizon)) {
      u.started = true;
      if (total > 0) {
        SpeechEvent ev;
        ev.response_id = u.segment.response_id;
        ev.segment_index = u.segment.segment_index;
        ev.is_last_segment = u.segment.is_last_segment;
        ev.state = SpeechState::kStarted;
        ev.text = u.segment.text;
        ev.stamp = u.anchor;
        ev.audio_offset_ns = u.response_offset;
        out.events.push_back(std::move(ev));
      }
    }
    while (u.next_sample < total && sample_time(u.next_sample) <= horizon) {
      const Nanos stamp = sample_time(u.next_sample);
      if (u.fade_end >= 0 && stamp >= u.fade_end) {
        u.next_sample = total;  // the rest of an interrupted utterance is never heard
        break;
      }
      AudioChunk chunk;
      chunk.response_id = u.segment.response_id;
      chunk.seq = chunk_seq_++;
      chunk.stamp = stamp;
      chunk.sample_rate = rate;
      const std::size_t n = std::min(per_chunk, total - u.next_sample);
      chunk.samples.assign(u.speech.pcm.begin() + static_cast<long>(u.next_sample),
                           u.speech.pcm.begin() + static_cast<long>(u.next_sample + n));
      if (u.fade_end >= 0) {
        // Linear ramp from the audio already handed out to silence at fade_end.
        const double span = static_cast<double>(u.fade_end - u.fade_start);
        for (std::size_t i = 0; i < n; ++i) {
          const Nanos t = sample_time(u.next_sample + i);
          const double g = span > 0 ? std::clamp(static_cast<double>(u.fade_end - t) / span, 0.0, 1.0) : 0.0;
          chunk.samples[i] = static_cast<std::int16_t>(std::lround(chunk.samples[i] * g));
        }
      }
      u.next_sample += n;
      out.audio.push_back(std::move(chunk));
    }
  }

  // Lips follow the utterance whose mouth time has come (the mouth leads its audio by `lead`).
  for (auto& u : scheduled_) {
    if (u.fade_end >= 0 || u.on_lips || u.speech.pcm.empty()) continue;
    if (now >= u.anchor - lead && now < utterance_end(u) - lead) {
      for (auto& other : scheduled_) other.on_lips = false;
      u.on_lips = true;
      lip_sync_.start(u.timeline, u.anchor, now);
    }
    break;
  }

  // Finished utterances leave the queue in order.
  while (!scheduled_.empty()) {
    Utterance& u = scheduled_.front();
    const Nanos end = u.fade_end >= 0 ? std::max(u.fade_end, u.fade_start) : utterance_end(u);
    if (now < end || (u.next_sample < u.speech.pcm.size() && u.fade_end < 0)) break;
    if (u.fade_end < 0 && !u.speech.pcm.empty()) {
      SpeechEvent ev;
      ev.response_id = u.segment.response_id;
      ev.segment_index = u.segment.segment_index;
      ev.is_last_segment = u.segment.is_last_segment;
      ev.state = SpeechState::kFinished;
      ev.text = u.segment.text;  // so a listener knows which segment ended (the last one ends the turn)
      ev.stamp = end;
      ev.audio_offset_ns = u.response_offset + (end - u.anchor);
      out.events.push_back(std::move(ev));
    }
    const bool was_on_lips = u.on_lips;
    scheduled_.pop_front();
    const bool next_on_lips = !scheduled_.empty() && scheduled_.front().fade_end < 0 && !scheduled_.front().speech.pcm.empty() &&
                              now >= scheduled_.front().anchor - lead;
    if (was_on_lips && !next_on_lips && lip_sync_.speaking()) lip_sync_.finish(now);
  }
}

TickResult AnimationEngine::tick(Nanos now) {
  TickResult out;
  tick(now, out);
  return out;
}

void AnimationEngine::tick(Nanos now, TickResult& out) {
  out.audio.clear();
  out.events.clear();
  out.body.clear();
  std::lock_guard<realtime::PiMutex> lock(mutex_);
  const Nanos period = tick_period();
  Nanos elapsed = last_tick_ < 0 ? period : now - last_tick_;
  elapsed = std::clamp<Nanos>(elapsed, 0, 10 * period);
  const double dt = to_seconds(elapsed);
  last_tick_ = now;

  apply_inputs_locked(now);
  if (backchannel_due_ >= 0 && now >= backchannel_due_ && agent_state_ == AgentState::kThinking) {
    // The answer is late: acknowledge what was said with a small nod.
    backchannel_due_ = -1;
    if (const auto* clip = gesture_player_.choose(config_.thinking.backchannel_category, "", now)) {
      gesture_player_.play(*clip, now, 1.0, static_cast<float>(config_.thinking.backchannel_intensity), 0.0f);
      body_events_.push_back(BodyEvent{"backchannel", clip->name, to_millis(now - thinking_since_), now});
    }
  }
  if (!body_events_.empty()) {
    out.body.insert(out.body.end(), body_events_.begin(), body_events_.end());
    body_events_.clear();
  }
  schedule_locked(now, out.events);
  if (pending_interrupt_) {
    pending_interrupt_ = false;
    interrupt_locked(now, out.events);
  }
  advance_speech_locked(now, out);

  // Speech state for gaze and blinks.
  const Nanos lead = static_cast<Nanos>(rig_.lip_lead_ms * 1e6);
  bool speaking = false;
  double turn_remaining_ms = -1.0;
  for (const auto& u : scheduled_) {
    if (u.fade_end < 0 && !u.speech.pcm.empty() && now >= u.anchor - lead) speaking = true;
  }
  if (speaking && scheduled_.back().segment.is_last_segment) {
    turn_remaining_ms = to_millis(utterance_end(scheduled_.back()) - now);
  }
  gaze_.set_speech(speaking, turn_remaining_ms);
  const bool conversation = speaking || agent_state_ != AgentState::kIdle || gaze_target_locked().present;
  idle_.set_context(conversation ? BlinkContext::kConversation : BlinkContext::kRest);

  // Layers.
  LayerPose& idle_layer = timeline_.layer(LayerId::kIdle);
  LayerPose& gesture_layer = timeline_.layer(LayerId::kGesture);
  LayerPose& gaze_layer = timeline_.layer(LayerId::kGaze);
  LayerPose& expression_layer = timeline_.layer(LayerId::kExpression);
  LayerPose& lip_layer = timeline_.layer(LayerId::kLipSync);
  LayerPose& blink_layer = timeline_.layer(LayerId::kBlink);
  for (LayerPose* l : {&idle_layer, &gesture_layer, &gaze_layer, &expression_layer, &lip_layer, &blink_layer}) l->clear();
  gesture_player_.update(now, gesture_layer);
  gaze_.update(now, dt, gaze_layer);
  if (gaze_.take_blink_request()) idle_.request_blink(now);
  idle_.update(now, dt, idle_layer, blink_layer);
  expression_.update(now, expression_layer);
  lip_sync_.update(now, dt, lip_layer);

  // A viseme event whenever the mouth's viseme changes.
  const Viseme viseme = lip_sync_.current_viseme();
  if (viseme != last_viseme_) {
    const VisemeKey* key = lip_sync_.current_key();
    const Utterance* on_lips = nullptr;
    for (const auto& u : scheduled_) {
      if (u.on_lips) on_lips = &u;
    }
    if (key && on_lips) {
      SpeechEvent ev;
      ev.response_id = on_lips->segment.response_id;
      ev.segment_index = on_lips->segment.segment_index;
      ev.is_last_segment = on_lips->segment.is_last_segment;
      ev.state = SpeechState::kViseme;
      ev.viseme = viseme_name(viseme);
      ev.sapi_id = key->sapi_id;
      ev.stamp = on_lips->anchor + static_cast<Nanos>(key->start_ms * 1e6);
      ev.audio_offset_ns = on_lips->response_offset + static_cast<Nanos>(key->start_ms * 1e6);
      out.events.push_back(std::move(ev));
    }
    last_viseme_ = viseme;
  }

  out.frame.seq = frame_seq_++;
  out.frame.stamp = now;
  out.frame.viseme = viseme;
  timeline_.evaluate(now, out.frame.values);
}

}  // namespace nadine::animation
