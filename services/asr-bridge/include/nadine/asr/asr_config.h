#pragma once
// The asr: section of the config (services/asr-bridge/config.yaml), as plain structs.
#include <cstdint>
#include <string>

#include "nadine/asr/asr_backend.h"
#include "nadine/asr/echo_canceller.h"
#include "nadine/asr/end_of_turn.h"
#include "nadine/asr/endpointer.h"
#include "nadine/asr/gcc_phat.h"
#include "nadine/asr/self_voice_gate.h"
#include "nadine/asr/speaker_attribution.h"
#include "nadine/asr/voice_detector.h"
#include "nadine/common/config.h"

namespace nadine::asr {

struct AsrConfig {
  std::string backend = "pocketsphinx";  // pocketsphinx | http | text
  int mic_id = -1;                       // listen to this mic only; -1 = the first one heard
  int asr_channel = -1;                  // channel fed to VAD/ASR; -1 = mean of all channels
  std::string vad = "energy";            // energy | webrtc (when built with webrtc-audio-processing)
  int webrtc_likelihood = 1;             // 0 (fewest false alarms) .. 3 (fewest clipped words)
  std::uint32_t partial_interval_ms = 200;  // partial transcripts this often; 0 = none
  EnergyVadConfig energy;
  EndpointerConfig endpoint;
  EndOfTurnConfig end_of_turn;  // read from asr.endpoint too (mode, *_silence_ms, speculative, rate, pitch)
  SelfVoiceConfig self_voice;
  EchoCancelConfig echo_cancel;
  DirectionConfig direction;
  AttributionConfig attribution;
  PocketsphinxConfig pocketsphinx;
  HttpAsrConfig http;
};

// Reads the asr section (every key, with ranges); NADINE_ASR_URL fills http.url when it is empty.
AsrConfig read_asr_config(ConfigNode asr);

}  // namespace nadine::asr
