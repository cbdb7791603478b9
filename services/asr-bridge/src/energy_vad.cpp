#include <algorithm>
#include <cmath>

#include "nadine/asr/voice_detector.h"

namespace nadine::asr {

double frame_dbfs(const float* samples, std::size_t count) {
  if (count == 0) return -120.0;
  double sum = 0;
  for (std::size_t i = 0; i < count; ++i) sum += static_cast<double>(samples[i]) * samples[i];
  const double mean = sum / static_cast<double>(count) / (32768.0 * 32768.0);
  return std::max(-120.0, 10.0 * std::log10(mean + 1e-15));
}

EnergyVad::EnergyVad(EnergyVadConfig config, std::uint32_t sample_rate)
    : config_(config), sample_rate_(sample_rate), floor_db_(config.initial_floor_dbfs) {}

void EnergyVad::reset() {
  floor_db_ = config_.initial_floor_dbfs;
  last_db_ = -120.0;
  in_speech_ = false;
}

void EnergyVad::track(double energy_db, std::size_t count) {
  // The floor is a slow-rising minimum: quiet gaps between words pull it down at once, steady
  // louder noise lifts it within seconds, and speech (never steady) barely moves it.
  if (energy_db < floor_db_) {
    floor_db_ = energy_db;
  } else {
    const double rise = config_.floor_rise_db_per_s * static_cast<double>(count) / sample_rate_;
    floor_db_ = std::min(energy_db, floor_db_ + rise);
  }
  floor_db_ = std::max(floor_db_, config_.lowest_floor_dbfs);
}

bool EnergyVad::is_speech(const float* samples, std::size_t count) {
  last_db_ = frame_dbfs(samples, count);
  const double margin = in_speech_ ? config_.continue_margin_db : config_.start_margin_db;
  in_speech_ = last_db_ > std::max(floor_db_ + margin, config_.min_speech_dbfs);
  track(last_db_, count);
  return in_speech_;
}

bool EnergyVad::classify(const float* samples, std::size_t count) {
  last_db_ = frame_dbfs(samples, count);
  const double margin = in_speech_ ? config_.continue_margin_db : config_.start_margin_db;
  in_speech_ = last_db_ > std::max(floor_db_ + margin, config_.min_speech_dbfs);
  return in_speech_;
}

void EnergyVad::skip(const float* samples, std::size_t count) {
  last_db_ = frame_dbfs(samples, count);
  in_speech_ = false;
}

}  // namespace nadine::asr
