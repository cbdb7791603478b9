#include "nadine/asr/asr_pipeline.h"

#include <algorithm>
#include <cstdlib>

#include "nadine/common/log.h"

namespace nadine::asr {

namespace {

// Far-end audio this recent (on the microphone's time line) means the canceller is working.
constexpr Nanos kFarEndFresh = 1'000'000'000;

Result<std::unique_ptr<AsrBackend>> build_backend(const AsrConfig& c) {
  if (c.backend == "text") return make_text_backend();
  if (c.backend == "pocketsphinx") return make_pocketsphinx_backend(c.pocketsphinx);
  if (c.backend == "http") {
    const char* key = c.http.api_key_env.empty() ? nullptr : std::getenv(c.http.api_key_env.c_str());
    auto http = make_http_backend(c.http, key ? key : "");
    if (c.http.fallback == "none") return http;
    auto fallback = make_pocketsphinx_backend(c.pocketsphinx);
    if (!fallback) {
      log::warn("asr: no pocketsphinx fallback for the http backend: {}", fallback.error().describe());
      return http;
    }
    return make_fallback_backend(std::move(http), std::move(fallback).value(), c.http.fallback_confidence);
  }
  return make_error(ErrorCode::kInvalidArgument, "unknown asr backend '" + c.backend + "'");
}

}  // namespace

Result<std::unique_ptr<AsrPipeline>> AsrPipeline::create(const AsrConfig& config, std::string id_prefix) {
  auto backend = build_backend(config);
  if (!backend) return backend.error();
  std::unique_ptr<VoiceDetector> vad;
  if (config.vad == "webrtc") {
    auto made = make_webrtc_vad(config.webrtc_likelihood);
    if (!made) return made.error();
    vad = std::move(made).value();
  } else {
    vad = std::make_unique<EnergyVad>(config.energy, kAsrSampleRate);
  }
  std::unique_ptr<EchoCanceller> echo;
  if (echo_cancellation_wanted(config.echo_cancel)) {
    auto made = EchoCanceller::create(config.echo_cancel);
    if (!made) return made.error();
    echo = std::move(made).value();
  }
  return std::make_unique<AsrPipeline>(config, std::move(backend).value(), std::move(vad), std::move(id_prefix),
                                       std::move(echo));
}

AsrPipeline::AsrPipeline(AsrConfig config, std::unique_ptr<AsrBackend> backend, std::unique_ptr<VoiceDetector> vad,
                         std::string id_prefix, std::unique_ptr<EchoCanceller> echo)
    : config_(std::move(config)),
      backend_(std::move(backend)),
      vad_(std::move(vad)),
      id_prefix_(std::move(id_prefix)),
      endpointer_(config_.endpoint),
      gate_(config_.self_voice),
      attribution_(config_.attribution),
      echo_(std::move(echo)),
      level_(config_.energy, kAsrSampleRate),
      mic_id_(config_.mic_id),
      pitch_(config_.end_of_turn.pitch, kAsrSampleRate),
      rate_(config_.end_of_turn.rate_smoothing) {}

AsrPipeline::~AsrPipeline() = default;

bool AsrPipeline::in_utterance() const { return endpointer_.in_utterance(); }

std::string AsrPipeline::next_utterance_id() { return id_prefix_ + "-" + std::to_string(++counter_); }

void AsrPipeline::restart_stream(const audio::AudioChunk& chunk) {
  format_ = audio::AudioFormat{chunk.sample_rate, chunk.channels};
  resampler_ = std::make_unique<Resampler>(chunk.sample_rate, kAsrSampleRate);
  if (config_.direction.enabled && chunk.channels >= 2 && config_.direction.left_channel < chunk.channels &&
      config_.direction.right_channel < chunk.channels)
    gcc_ = std::make_unique<GccPhat>(config_.direction, chunk.sample_rate);
  else
    gcc_.reset();
  gate_.rebase(audio_now_, chunk.stamp);  // robot speech announced before this audio still counts
  origin_ = chunk.stamp;
  samples_out_ = 0;
  pending_.clear();
  uncleaned_.clear();
  have_stream_ = true;
}

std::vector<AsrEvent> AsrPipeline::on_audio(const audio::AudioChunk& chunk) {
  std::vector<AsrEvent> out;
  if (chunk.channels == 0 || chunk.sample_rate < 8000 || chunk.sample_rate > 192000 ||
      chunk.samples.size() % chunk.channels != 0) {
    if (stats_.malformed_chunks++ == 0)
      log::warn("asr: dropping malformed audio chunk from mic {} ({} Hz, {} channels, {} samples)", chunk.mic_id,
                chunk.sample_rate, chunk.channels, chunk.samples.size());
    return out;
  }
  if (mic_id_ < 0) {
    mic_id_ = chunk.mic_id;
    log::info("asr: listening to microphone {}", mic_id_);
  }
  if (chunk.mic_id != mic_id_) {
    ++stats_.foreign_chunks;
    return out;
  }
  ++stats_.chunks;

  const bool format_changed = have_stream_ && !(format_ == audio::AudioFormat{chunk.sample_rate, chunk.channels});
  bool restart = !have_stream_ || format_changed;
  if (have_stream_ && chunk.seq != last_seq_ + 1) {
    if (chunk.seq > last_seq_) {
      stats_.missing_chunks += chunk.seq - last_seq_ - 1;
      // The far-end audio that played during the lost chunks has no microphone audio to meet.
      if (echo_) echo_->skip_far_end(static_cast<Nanos>(chunk.seq - last_seq_ - 1) * chunk.duration());
      log::warn("asr: mic {} skipped {} chunk(s) after seq {}", mic_id_, chunk.seq - last_seq_ - 1, last_seq_);
    } else {
      log::info("asr: mic {} restarted at seq {}", mic_id_, chunk.seq);
    }
    restart = true;  // re-anchor audio time on this chunk's stamp
  }
  last_seq_ = chunk.seq;
  if (restart) restart_stream(chunk);

  const Nanos chunk_end = chunk.stamp + chunk.duration();
  audio_now_ = chunk_end;
  const bool gated = gate_.gated(chunk.stamp, chunk_end);
  if (gate_.expired() > stats_.gate_expired) {
    stats_.gate_expired = gate_.expired();
    log::warn("asr: robot speech never finished; hearing again after {} ms", config_.self_voice.max_gate_ms);
  }
  if (gated) ++stats_.gated_chunks;

  const int channel = config_.asr_channel < chunk.channels ? config_.asr_channel : -1;
  extract_mono(chunk.samples.data(), chunk.frames(), chunk.channels, channel, mono_);
  resampled_.clear();
  resampler_->process(mono_.data(), mono_.size(), resampled_);
  if (echo_) {
    // The canceller works on whole 10 ms frames; a remainder waits for the next chunk.
    uncleaned_.insert(uncleaned_.end(), resampled_.begin(), resampled_.end());
    const std::size_t whole = uncleaned_.size() / EchoCanceller::kFrame * EchoCanceller::kFrame;
    // Capture time of uncleaned_[0]: the samples before it are framed or waiting in pending_.
    const Nanos at = origin_ + static_cast<Nanos>((samples_out_ + pending_.size()) * kNanosPerSecond / kAsrSampleRate);
    echo_->process(uncleaned_.data(), whole, at);
    pending_.insert(pending_.end(), uncleaned_.begin(), uncleaned_.begin() + static_cast<std::ptrdiff_t>(whole));
    uncleaned_.erase(uncleaned_.begin(), uncleaned_.begin() + static_cast<std::ptrdiff_t>(whole));
  } else {
    pending_.insert(pending_.end(), resampled_.begin(), resampled_.end());
  }

  const std::size_t frame_len = kAsrSampleRate * config_.endpoint.frame_ms / 1000;
  // The canceller only lets gated audio through when it has the robot's audio to cancel: without
  // speech/audio_out (lost, or not published) the gate works exactly as without a canceller.
  const bool cancelling = cancelling_now();
  std::size_t used = 0;
  bool any_speech = false;
  while (pending_.size() - used >= frame_len) {
    const Nanos stamp = origin_ + static_cast<Nanos>(samples_out_ * kNanosPerSecond / kAsrSampleRate);
    samples_out_ += frame_len;
    const float* frame = pending_.data() + used;
    used += frame_len;
    // Gated frames teach the VAD nothing. Without the canceller they are never speech; with it
    // they are speech only above the stricter barge-in threshold.
    bool speech = false;
    if (gated) {
      if (cancelling) {
        speech = barge_in_speech(frame, frame_len);
      } else {
        vad_->skip(frame, frame_len);
      }
      level_.skip(frame, frame_len);
    } else {
      speech = vad_->is_speech(frame, frame_len);
      level_.is_speech(frame, frame_len);
    }
    any_speech = any_speech || speech;
    const bool was_open = endpointer_.in_utterance();
    on_frame(frame, frame_len, stamp, speech, out);
    if (gated && !was_open && endpointer_.in_utterance()) ++stats_.barge_in_turns;
  }
  pending_.erase(pending_.begin(), pending_.begin() + static_cast<std::ptrdiff_t>(used));

  // Direction from speech only: sum this chunk while it holds speech; forget the sum after a quiet
  // spell with no turn open, so a cough long ago does not bias the next utterance.
  if (gcc_ && !gated) {
    if (any_speech) {
      gcc_->add_frame(chunk.samples.data(), chunk.frames(), chunk.channels);
      quiet_ = 0;
    } else if (!endpointer_.in_utterance()) {
      quiet_ += chunk.duration();
      if (quiet_ > millis(config_.endpoint.preroll_ms)) gcc_->reset();
    }
  }
  return out;
}

bool AsrPipeline::cancelling_now() const {
  // Converged implies the canceller has had a second of the robot's audio.
  if (!echo_ || !echo_->converged()) return false;
  if (config_.echo_cancel.align == "stamps") {
    // The robot's audio plays around now (or is queued to play soon) on the microphone's clock.
    const Nanos until = echo_->far_end_played_until();
    const Nanos ahead = millis(std::max<std::uint32_t>(config_.echo_cancel.max_far_end_ms, 1000)) + kFarEndFresh;
    return until + kFarEndFresh >= audio_now_ && until <= audio_now_ + ahead;
  }
  return audio_now_ >= far_seen_at_ && audio_now_ - far_seen_at_ <= kFarEndFresh;
}

bool AsrPipeline::barge_in_speech(const float* frame, std::size_t count) {
  const bool voice = vad_->classify(frame, count);
  const double margin = endpointer_.in_utterance() ? config_.energy.continue_margin_db : config_.energy.start_margin_db;
  const double threshold = std::max(level_.noise_floor_dbfs() + margin, config_.energy.min_speech_dbfs) +
                           config_.self_voice.barge_in_margin_db;
  return voice && frame_dbfs(frame, count) > threshold;
}

void AsrPipeline::on_frame(const float* frame, std::size_t count, Nanos stamp, bool speech,
                           std::vector<AsrEvent>& out) {
  const Nanos frame_duration = millis(config_.endpoint.frame_ms);
  if (endpointer_.in_utterance()) {
    pitch_.push(frame, count, stamp);
    if (speech) {
      decided_ = false;
      if (tentative_open_) {
        // The person goes on: the tentative answer must not be spoken.
        tentative_open_ = false;
        ++stats_.cancelled;
        UtteranceEvent u = transcript_event("", endpointer_.speech_end());
        u.turn_state = "cancelled";
        out.emplace_back(std::move(u));
      }
    } else if (!decided_ && endpointer_.silence() + frame_duration >= millis(config_.end_of_turn.decide_after_ms)) {
      decide_pause(out);
    }
  }
  Endpointer::Step step = endpointer_.push(frame, count, stamp, speech);
  if (step.started) {
    pitch_.reset();
    pitch_.push(frame, count, stamp);
    decided_ = tentative_open_ = false;
    decision_ = EndOfTurnDecision{};
    utterance_id_ = next_utterance_id();
    last_partial_.clear();
    next_partial_ = stamp + millis(config_.partial_interval_ms);
    backend_ok_ = false;
    if (backend_->transcribes_audio()) {
      Status begun = backend_->begin_utterance();
      if (!begun) {
        ++stats_.backend_errors;
        log::warn("asr: {} cannot start an utterance: {}", backend_->name(), begun.error().describe());
      }
      backend_ok_ = begun.ok();
    }
    VoiceActivityEvent va;
    va.mic_id = static_cast<std::uint16_t>(std::max(mic_id_, 0));
    va.speaking = true;
    va.stamp = endpointer_.utterance_start();
    if (gcc_) {
      if (auto d = gcc_->estimate()) va.direction_deg = d->degrees;
    }
    out.emplace_back(std::move(va));
  }
  if (backend_ok_ && !step.audio.empty()) {
    Status fed = backend_->feed(step.audio.data(), step.audio.size());
    if (!fed) {
      ++stats_.backend_errors;
      log::warn("asr: {} refused audio: {}", backend_->name(), fed.error().describe());
      backend_->cancel();
      backend_ok_ = false;
    }
  }
  if (step.ended) {
    finish_utterance(step.discarded, out);
    return;
  }
  if (endpointer_.in_utterance() && backend_ok_ && config_.partial_interval_ms > 0 && stamp + millis(config_.endpoint.frame_ms) >= next_partial_) {
    next_partial_ += millis(config_.partial_interval_ms);
    if (auto text = backend_->partial(); text && !text->empty() && *text != last_partial_) {
      last_partial_ = *text;
      UtteranceEvent u;
      u.utterance_id = utterance_id_;
      u.text = *text;
      u.start = endpointer_.utterance_start();
      u.end = stamp + millis(config_.endpoint.frame_ms);
      u.is_final = false;
      u.mic_id = static_cast<std::uint16_t>(std::max(mic_id_, 0));
      u.backend = backend_->name();
      if (gcc_) {
        if (auto d = gcc_->estimate()) u.direction_deg = d->degrees;
      }
      const Attribution who = attribution_.attribute(u.direction_deg, audio_now_);
      u.user_id = who.user_id;
      u.attribution = who.reason;
      out.emplace_back(std::move(u));
    }
  }
}

UtteranceEvent AsrPipeline::transcript_event(const std::string& text, Nanos end) {
  UtteranceEvent u;
  u.utterance_id = utterance_id_;
  u.text = text;
  u.start = endpointer_.utterance_start();
  u.end = end;
  u.is_final = false;
  u.mic_id = static_cast<std::uint16_t>(std::max(mic_id_, 0));
  u.backend = backend_->name();
  if (gcc_) {
    if (auto d = gcc_->estimate()) u.direction_deg = d->degrees;
  }
  const Attribution who = attribution_.attribute(u.direction_deg, audio_now_);
  u.user_id = who.user_id;
  u.attribution = who.reason;
  return u;
}

void AsrPipeline::decide_pause(std::vector<AsrEvent>& out) {
  decided_ = true;
  const EndOfTurnConfig& c = config_.end_of_turn;
  const bool adaptive = c.mode == "adaptive";
  std::string text;
  if ((adaptive || c.speculative) && backend_ok_) {
    if (auto partial = backend_->partial()) text = *partial;
  }
  if (text.empty()) text = last_partial_;
  TurnCues cues;
  cues.text = text;
  const double speech_s = to_seconds(endpointer_.speech_end() - endpointer_.utterance_start());
  if (adaptive) {
    cues.pitch = pitch_.summary(endpointer_.speech_end());
    cues.syllables_per_s = rate_.current(text, speech_s);
  }
  decision_ = decide_end_of_turn(c, config_.endpoint.end_silence_ms, cues);
  endpointer_.set_end_silence(millis(decision_.silence_ms));
  log::debug("asr: pause after \"{}\": text {}, pitch {} ({:.1f} st/s), rate x{:.2f}: end after {} ms ({})", text,
             to_string(decision_.text), to_string(decision_.pitch), cues.pitch.slope_st_per_s, decision_.rate_factor,
             decision_.silence_ms, decision_.reason);
  // A tentative final is only worth sending when the turn does not end on this very frame and
  // there is text to answer.
  const Nanos after_this_frame = endpointer_.silence() + millis(config_.endpoint.frame_ms);
  if (!c.speculative || text.empty() || after_this_frame >= millis(decision_.silence_ms)) return;
  UtteranceEvent u = transcript_event(text, endpointer_.speech_end());
  u.turn_state = "tentative";
  u.end_silence_ms = decision_.silence_ms;
  u.end_reason = decision_.reason;
  tentative_open_ = true;
  ++stats_.tentatives;
  out.emplace_back(std::move(u));
}

void AsrPipeline::finish_utterance(bool discarded, std::vector<AsrEvent>& out) {
  const bool had_tentative = tentative_open_;
  tentative_open_ = false;
  decided_ = false;
  std::optional<DirectionEstimate> direction;
  if (gcc_) direction = gcc_->estimate();
  VoiceActivityEvent va;
  va.mic_id = static_cast<std::uint16_t>(std::max(mic_id_, 0));
  va.speaking = false;
  va.stamp = endpointer_.speech_end();
  if (direction) va.direction_deg = direction->degrees;
  out.emplace_back(va);
  if (gcc_) gcc_->reset();
  quiet_ = 0;

  // A tentative final that gets no confirmed one is withdrawn, so nobody waits for it.
  auto withdraw = [&] {
    if (!had_tentative) return;
    ++stats_.cancelled;
    UtteranceEvent c = transcript_event("", endpointer_.speech_end());
    c.turn_state = "cancelled";
    out.emplace_back(std::move(c));
  };
  if (discarded) {
    ++stats_.discarded;
    if (backend_ok_) backend_->cancel();
    backend_ok_ = false;
    withdraw();
    return;
  }
  if (!backend_ok_) {
    withdraw();
    return;
  }
  backend_ok_ = false;
  auto transcript = backend_->end_utterance();
  if (!transcript) {
    ++stats_.backend_errors;
    log::warn("asr: {} failed on utterance {}: {}", backend_->name(), utterance_id_, transcript.error().describe());
    withdraw();
    return;
  }
  if (transcript->text.empty()) {
    ++stats_.empty;
    withdraw();
    return;
  }
  rate_.end_turn(transcript->text, to_seconds(endpointer_.speech_end() - endpointer_.utterance_start()));
  UtteranceEvent u;
  u.utterance_id = utterance_id_;
  u.text = transcript->text;
  u.confidence = transcript->confidence;
  u.start = endpointer_.utterance_start();
  u.end = endpointer_.speech_end();
  if (direction) u.direction_deg = direction->degrees;
  u.is_final = true;
  u.turn_state = "confirmed";
  u.end_silence_ms = decision_.silence_ms;
  u.end_reason = decision_.reason;
  u.mic_id = static_cast<std::uint16_t>(std::max(mic_id_, 0));
  u.backend = transcript->backend;
  const Attribution who = attribution_.attribute(u.direction_deg, audio_now_);
  u.user_id = who.user_id;
  u.attribution = who.reason;
  ++stats_.utterances;
  out.emplace_back(std::move(u));
}

std::vector<AsrEvent> AsrPipeline::on_robot_speech(RobotSpeechState state) {
  std::vector<AsrEvent> out;
  if (!gate_.on_robot_speech(state, audio_now_) || !endpointer_.in_utterance()) return out;
  // The robot starts talking during an open turn. If the turn opened just before, it was the
  // robot's own voice arriving ahead of its "started" message: drop it. Otherwise the user had
  // been speaking and the turn ends here.
  const bool own_voice = endpointer_.utterance_start() + millis(config_.self_voice.lead_ms) >= gate_.started_at();
  // With the canceller the user's turn need not end: it goes on under the barge-in threshold.
  if (!own_voice && cancelling_now()) return out;
  Endpointer::Step step = endpointer_.finish_now();
  if (own_voice) {
    ++stats_.self_voice;
    if (tentative_open_) {
      tentative_open_ = false;
      ++stats_.cancelled;
      UtteranceEvent c = transcript_event("", endpointer_.speech_end());
      c.turn_state = "cancelled";
      out.emplace_back(std::move(c));
    }
    decided_ = false;
    if (backend_ok_) backend_->cancel();
    backend_ok_ = false;
    VoiceActivityEvent va;
    va.mic_id = static_cast<std::uint16_t>(std::max(mic_id_, 0));
    va.speaking = false;
    va.stamp = audio_now_;
    out.emplace_back(va);
    if (gcc_) gcc_->reset();
    return out;
  }
  finish_utterance(step.discarded, out);
  return out;
}

void AsrPipeline::on_far_end(const audio::AudioChunk& chunk) {
  if (!echo_) return;
  ++stats_.far_end_chunks;
  far_seen_at_ = audio_now_;
  if (config_.echo_cancel.align == "stamps" && have_stream_ && !stats_.far_end_misaligned) {
    const Nanos off = chunk.stamp - audio_now_;
    if (off > millis(config_.echo_cancel.max_far_end_ms) + 2 * kFarEndFresh || off < -2 * kFarEndFresh) {
      stats_.far_end_misaligned = true;
      log::warn("asr: speech/audio_out stamps are {:.1f} s from the microphone's: not the same clock? The echo "
                "canceller cannot align them (asr.echo_cancel.align: arrival does not need it)",
                static_cast<double>(off) / 1e9);
    }
  }
  echo_->on_far_end(chunk);
}

void AsrPipeline::on_faces(std::vector<FaceBearing> faces) { attribution_.on_faces(std::move(faces), audio_now_); }

void AsrPipeline::on_user_state(const std::string& user_id, bool present, bool is_active_user) {
  attribution_.on_user_state(user_id, present, is_active_user);
}

std::vector<AsrEvent> AsrPipeline::on_typed_text(const std::string& text, const std::string& user_id) {
  std::vector<AsrEvent> out;
  const auto first = text.find_first_not_of(" \t\r\n");
  if (first == std::string::npos) return out;
  const auto last = text.find_last_not_of(" \t\r\n");
  UtteranceEvent u;
  u.utterance_id = next_utterance_id();
  u.text = text.substr(first, last - first + 1);
  u.confidence = 1.0;
  u.start = u.end = audio_now_;
  u.is_final = true;
  u.turn_state = "confirmed";
  u.mic_id = static_cast<std::uint16_t>(std::max(mic_id_, 0));
  u.backend = "text";
  if (user_id.empty()) {
    const Attribution who = attribution_.attribute(std::nullopt, audio_now_);
    u.user_id = who.user_id;
    u.attribution = who.reason;
  } else {
    u.user_id = user_id;
    u.attribution = "typed by the user";
  }
  ++stats_.utterances;
  out.emplace_back(std::move(u));
  return out;
}

std::vector<AsrEvent> AsrPipeline::flush() {
  std::vector<AsrEvent> out;
  if (!endpointer_.in_utterance()) return out;
  Endpointer::Step step = endpointer_.finish_now();
  finish_utterance(step.discarded, out);
  return out;
}

}  // namespace nadine::asr
