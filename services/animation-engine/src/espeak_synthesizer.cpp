#include <espeak-ng/speak_lib.h>

#include <cstring>
#include <mutex>

#include "nadine/animation/speech_synthesizer.h"

namespace nadine::animation {
namespace {

std::mutex& espeak_mutex() {
  static std::mutex mutex;
  return mutex;
}

// espeak-ng is initialised once per process; later calls reuse the sample rate.
int g_sample_rate = 0;
std::string g_data_path;
std::string g_voice;

// The callback gets the SynthesizedSpeech through the event's user_data.
int on_synth(short* wav, int samples, espeak_EVENT* events) {
  if (events == nullptr) return 0;
  auto* out = static_cast<SynthesizedSpeech*>(events->user_data);
  if (out == nullptr) return 0;
  if (wav != nullptr && samples > 0) out->pcm.insert(out->pcm.end(), wav, wav + samples);
  for (espeak_EVENT* ev = events; ev->type != espeakEVENT_LIST_TERMINATED; ++ev) {
    const double ms = static_cast<double>(ev->audio_position);
    switch (ev->type) {
      case espeakEVENT_PHONEME: {
        // id.string is char[8] and not NUL-terminated when all 8 bytes are used.
        const char* s = ev->id.string;
        std::size_t n = 0;
        while (n < sizeof(ev->id.string) && s[n] != '\0') ++n;
        out->phonemes.push_back(PhonemeEvent{std::string(s, n), ms});
        break;
      }
      case espeakEVENT_WORD:
        out->words.push_back(WordEvent{ms, ev->text_position, ev->length});
        break;
      case espeakEVENT_MARK:
        out->marks.push_back(MarkEvent{ms, ev->id.name ? std::string(ev->id.name) : std::string()});
        break;
      default:
        break;
    }
  }
  return 0;  // 0 = continue synthesis
}

}  // namespace

Result<std::unique_ptr<EspeakSynthesizer>> EspeakSynthesizer::create(const std::string& data_path) {
  std::lock_guard<std::mutex> lock(espeak_mutex());
  if (g_sample_rate == 0) {
    const int rate = espeak_Initialize(AUDIO_OUTPUT_SYNCHRONOUS, 0, data_path.empty() ? nullptr : data_path.c_str(),
                                       espeakINITIALIZE_PHONEME_EVENTS | espeakINITIALIZE_DONT_EXIT);
    if (rate <= 0) {
      return make_error(ErrorCode::kUnavailable,
                        "espeak-ng failed to initialise (data path '" +
                            (data_path.empty() ? std::string("default") : data_path) + "')");
    }
    espeak_SetSynthCallback(on_synth);
    g_sample_rate = rate;
    g_data_path = data_path;
  } else if (data_path != g_data_path) {
    return make_error(ErrorCode::kInvalidArgument,
                      "espeak-ng is already initialised with data path '" + g_data_path + "'");
  }
  return std::unique_ptr<EspeakSynthesizer>(new EspeakSynthesizer(g_sample_rate));
}

Result<SynthesizedSpeech> EspeakSynthesizer::synthesize(const std::string& text, const Prosody& prosody, bool ssml) {
  std::lock_guard<std::mutex> lock(espeak_mutex());
  if (prosody.voice != g_voice) {
    if (espeak_SetVoiceByName(prosody.voice.c_str()) != EE_OK) {
      return make_error(ErrorCode::kInvalidArgument, "espeak-ng has no voice '" + prosody.voice + "'");
    }
    g_voice = prosody.voice;
  }
  espeak_SetParameter(espeakRATE, prosody.rate_wpm, 0);
  espeak_SetParameter(espeakPITCH, prosody.pitch, 0);
  espeak_SetParameter(espeakRANGE, prosody.pitch_range, 0);
  espeak_SetParameter(espeakVOLUME, prosody.volume, 0);

  SynthesizedSpeech out;
  out.sample_rate = sample_rate_;
  unsigned int flags = espeakCHARS_UTF8 | (ssml ? espeakSSML : 0);
  const espeak_ERROR err = espeak_Synth(text.c_str(), text.size() + 1, 0, POS_CHARACTER, 0, flags, nullptr, &out);
  if (err != EE_OK) {
    return make_error(ErrorCode::kInternal, "espeak_Synth failed with code " + std::to_string(static_cast<int>(err)));
  }
  espeak_Synchronize();
  return out;
}

}  // namespace nadine::animation
