#include "nadine/animation/gesture.h"

#include <algorithm>
#include <cctype>
#include <cmath>

namespace nadine::animation {

float ClipTrack::sample(double t_ms) const {
  if (keys.empty()) return 0.0f;
  if (t_ms <= keys.front().t_ms) return keys.front().value;
  if (t_ms >= keys.back().t_ms) return keys.back().value;
  auto next = std::upper_bound(keys.begin(), keys.end(), t_ms, [](double t, const Keyframe& k) { return t < k.t_ms; });
  auto prev = next - 1;
  const double span = next->t_ms - prev->t_ms;
  const double s = span > 0 ? smoothstep((t_ms - prev->t_ms) / span) : 1.0;
  return static_cast<float>(prev->value + (next->value - prev->value) * s);
}

std::string normalise_category(std::string category) {
  for (char& c : category) {
    c = (c == ' ' || c == '-') ? '_' : static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  return category;
}

void GestureLibrary::read(ConfigNode node, const Rig& rig) {
  for (auto item : node.items("clips")) {
    GestureClip clip;
    item.require("name", clip.name);
    if (by_name(clip.name)) item.fail("name", "clip '" + clip.name + "' is defined twice");
    std::vector<std::string> categories;
    item.get("categories", categories);
    for (auto& c : categories) clip.categories.push_back(normalise_category(c));
    item.get("blend_in_ms", clip.blend_in_ms, 0.0, 5000.0);
    item.get("blend_out_ms", clip.blend_out_ms, 0.0, 5000.0);
    item.get("interruptible", clip.interruptible);
    item.get("min_gap_ms", clip.min_gap_ms, 0.0, 600000.0);
    auto channels = item.child("channels");
    if (channels.keys().empty()) item.fail("channels", "must key at least one channel");
    for (const auto& name : channels.keys()) {
      channels.skip(name);
      ClipTrack track;
      track.channel = rig.index_of(name);
      if (track.channel < 0) channels.fail(name, "is not a channel of the rig");
      const auto& spec = rig.channels[static_cast<std::size_t>(track.channel)];
      const YAML::Node keys = channels.yaml()[name];
      if (!keys.IsSequence() || keys.size() == 0) channels.fail(name, "must be a list of [ms, value] keys");
      for (std::size_t k = 0; k < keys.size(); ++k) {
        const YAML::Node key = keys[k];
        Keyframe frame;
        try {
          if (!key.IsSequence() || key.size() != 2) throw std::invalid_argument("shape");
          frame.t_ms = key[0].as<double>();
          frame.value = key[1].as<float>();
        } catch (const std::exception&) {
          channels.fail(name, "key " + std::to_string(k) + " must be [ms, value]");
        }
        if (!track.keys.empty() && frame.t_ms <= track.keys.back().t_ms) {
          channels.fail(name, "key times must increase (key " + std::to_string(k) + ")");
        }
        if (frame.t_ms < 0) channels.fail(name, "key times start at 0 ms or later");
        if (frame.value < spec.min || frame.value > spec.max) {
          channels.fail(name, "value " + std::to_string(frame.value) + " of key " + std::to_string(k) +
                                  " is outside the channel range [" + std::to_string(spec.min) + ", " +
                                  std::to_string(spec.max) + "]");
        }
        track.keys.push_back(frame);
      }
      clip.duration_ms = std::max(clip.duration_ms, track.keys.back().t_ms);
      clip.tracks.push_back(std::move(track));
    }
    channels.finish();
    item.get("duration_ms", clip.duration_ms, 1.0, 600000.0);
    if (clip.duration_ms <= 0) item.fail("channels", "the clip must last longer than 0 ms");
    clip.stroke_ms = clip.duration_ms / 2.0;
    auto sync = item.child("sync");
    sync.get("stroke", clip.stroke_ms, 0.0, clip.duration_ms);
    sync.finish();
    item.finish();
    clips_.push_back(std::move(clip));
  }
  node.finish();
}

GestureLibrary GestureLibrary::load_dir(const std::filesystem::path& dir, const Rig& rig) {
  GestureLibrary library;
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) {
    throw ConfigError(dir.string() + ": the gesture directory does not exist");
  }
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.is_regular_file() && entry.path().extension() == ".yaml") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  for (const auto& file : files) library.read(ConfigNode::load_file(file, false), rig);
  return library;
}

const GestureClip* GestureLibrary::by_name(const std::string& name) const {
  for (const auto& clip : clips_) {
    if (clip.name == name) return &clip;
  }
  return nullptr;
}

std::vector<const GestureClip*> GestureLibrary::by_category(const std::string& category) const {
  std::vector<const GestureClip*> out;
  const std::string wanted = normalise_category(category);
  for (const auto& clip : clips_) {
    if (std::find(clip.categories.begin(), clip.categories.end(), wanted) != clip.categories.end()) out.push_back(&clip);
  }
  return out;
}

StrokeAlignment align_stroke(double stroke_ms, const std::vector<double>& word_onsets_ms, double min_scale) {
  if (stroke_ms <= 0.0) return {};
  for (double w : word_onsets_ms) {
    if (w < min_scale * stroke_ms) continue;
    if (w >= stroke_ms) return {w - stroke_ms, 1.0};
    return {0.0, w / stroke_ms};
  }
  return {};
}

GesturePlayer::GesturePlayer(const Rig& rig, const GestureLibrary& library, GestureConfig config, std::uint64_t seed)
    : rig_(rig), library_(library), config_(config), rng_(seed), acc_value_(rig.size()), acc_weight_(rig.size()) {}

const GestureClip* GesturePlayer::choose(const std::string& category, const std::string& gesture, Nanos now) {
  if (!gesture.empty()) {
    if (const auto* clip = library_.by_name(gesture)) return clip;
  }
  auto family = library_.by_category(category);
  std::vector<const GestureClip*> ready;
  for (const auto* clip : family) {
    const auto last = last_played_.find(clip->name);
    if (last == last_played_.end() || now - last->second >= static_cast<Nanos>(clip->min_gap_ms * 1e6)) ready.push_back(clip);
  }
  if (ready.empty()) return nullptr;
  std::uniform_int_distribution<std::size_t> pick(0, ready.size() - 1);
  return ready[pick(rng_)];
}

void GesturePlayer::play(const GestureClip& clip, Nanos start, double prep_scale, float intensity, float arousal) {
  double amplitude = (1.0 + config_.amplitude_intensity_gain * (std::clamp(intensity, 0.0f, 1.0f) - 0.5)) *
                     (1.0 + config_.amplitude_arousal_gain * std::clamp(arousal, -1.0f, 1.0f));
  amplitude = std::clamp(amplitude, 0.3, 1.6);
  active_.push_back(Active{&clip, start, std::clamp(prep_scale, config_.min_prep_scale, 1.0), static_cast<float>(amplitude)});
  last_played_[clip.name] = start;
}

void GesturePlayer::interrupt(Nanos now) {
  for (auto& a : active_) {
    if (a.clip->interruptible && a.fade_out_at < 0) a.fade_out_at = now;
  }
}

double GesturePlayer::real_duration_ms(const Active& a) const {
  return a.prep_scale * a.clip->stroke_ms + (a.clip->duration_ms - a.clip->stroke_ms);
}

std::vector<std::string> GesturePlayer::active_names() const {
  std::vector<std::string> names;
  for (const auto& a : active_) names.push_back(a.clip->name);
  return names;
}

void GesturePlayer::update(Nanos now, LayerPose& out) {
  // Drop finished clips.
  active_.erase(std::remove_if(active_.begin(), active_.end(),
                               [&](const Active& a) {
                                 const double elapsed = to_millis(now - a.start);
                                 const bool ended = elapsed >= real_duration_ms(a);
                                 const bool faded = a.fade_out_at >= 0 && to_millis(now - a.fade_out_at) >= config_.interrupt_fade_ms;
                                 return ended || faded;
                               }),
                active_.end());
  std::fill(acc_value_.begin(), acc_value_.end(), 0.0f);
  std::fill(acc_weight_.begin(), acc_weight_.end(), 0.0f);
  // Compose in start order: each clip is an override over the ones before it.
  for (const auto& a : active_) {
    if (now < a.start) continue;
    const double elapsed = to_millis(now - a.start);
    const double duration = real_duration_ms(a);
    const double stroke_real = a.prep_scale * a.clip->stroke_ms;
    const double clip_t = elapsed < stroke_real ? elapsed / a.prep_scale : a.clip->stroke_ms + (elapsed - stroke_real);
    double w = 1.0;
    if (a.clip->blend_in_ms > 0) w *= smoothstep(elapsed / a.clip->blend_in_ms);
    if (a.clip->blend_out_ms > 0) w *= smoothstep((duration - elapsed) / a.clip->blend_out_ms);
    if (a.fade_out_at >= 0) w *= 1.0 - smoothstep(to_millis(now - a.fade_out_at) / config_.interrupt_fade_ms);
    if (w <= 0.0) continue;
    for (const auto& track : a.clip->tracks) {
      const auto c = static_cast<std::size_t>(track.channel);
      const float neutral = rig_.channels[c].neutral;
      const float x = neutral + (track.sample(clip_t) - neutral) * a.amplitude;
      const float W = acc_weight_[c];
      const float wn = static_cast<float>(w);
      const float combined = 1.0f - (1.0f - W) * (1.0f - wn);
      acc_value_[c] = combined > 0 ? (W * (1.0f - wn) * acc_value_[c] + wn * x) / combined : x;
      acc_weight_[c] = combined;
    }
  }
  for (std::size_t c = 0; c < acc_value_.size(); ++c) {
    out.set(static_cast<int>(c), acc_value_[c], acc_weight_[c], BlendMode::kOverride);
  }
}

}  // namespace nadine::animation
