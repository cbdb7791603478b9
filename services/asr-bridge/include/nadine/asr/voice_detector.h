#pragma once
// Frame-level speech/non-speech decisions on 16 kHz mono audio. Two implementations: an energy
// detector with an adaptive noise floor (always available) and WebRTC's VAD from Debian's
// webrtc-audio-processing (when the build found it).
#include <cstdint>
#include <memory>
#include <string>

#include "nadine/common/result.h"

namespace nadine::asr {

class VoiceDetector {
 public:
  virtual ~VoiceDetector() = default;
  virtual std::string name() const = 0;
  // One frame (10, 20 or 30 ms at 16 kHz) of int16-scaled samples; true when it holds speech.
  virtual bool is_speech(const float* samples, std::size_t count) = 0;
  // Called for frames that must not teach the detector anything (the robot is speaking).
  virtual void skip(const float* samples, std::size_t count) {}
  // A decision that, where the detector allows it, teaches it nothing (WebRTC's VAD adapts
  // internally whatever it is fed, so there it is is_speech).
  virtual bool classify(const float* samples, std::size_t count) { return is_speech(samples, count); }
  virtual void reset() = 0;
};

struct EnergyVadConfig {
  double start_margin_db = 12.0;     // enter speech when the frame is this far above the noise floor
  double continue_margin_db = 6.0;   // stay in speech while this far above it (hysteresis)
  double min_speech_dbfs = -50.0;    // never speech below this level, however quiet the room
  double floor_rise_db_per_s = 2.0;  // how fast the floor follows rising noise (it drops at once)
  double initial_floor_dbfs = -60.0;
  double lowest_floor_dbfs = -90.0;  // digital silence must not drag the floor to -inf
};

class EnergyVad final : public VoiceDetector {
 public:
  EnergyVad(EnergyVadConfig config, std::uint32_t sample_rate);
  std::string name() const override { return "energy"; }
  bool is_speech(const float* samples, std::size_t count) override;
  void skip(const float* samples, std::size_t count) override;
  bool classify(const float* samples, std::size_t count) override;
  void reset() override;
  double noise_floor_dbfs() const { return floor_db_; }
  double last_energy_dbfs() const { return last_db_; }

 private:
  void track(double energy_db, std::size_t count);

  EnergyVadConfig config_;
  std::uint32_t sample_rate_;
  double floor_db_;
  double last_db_ = -120.0;
  bool in_speech_ = false;
};

// dBFS of a frame (full scale = int16 32768), at least -120.
double frame_dbfs(const float* samples, std::size_t count);

// True when this build links webrtc-audio-processing.
bool webrtc_vad_available();
// WebRTC VAD (webrtc::AudioProcessing's VoiceDetection) with likelihood 0 (very low: fewest false
// alarms) .. 3 (high: fewest clipped words). kUnavailable when not built in.
Result<std::unique_ptr<VoiceDetector>> make_webrtc_vad(int likelihood);

}  // namespace nadine::asr
