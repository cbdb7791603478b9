# asr-bridge: voice activity, self-voice gating, speech to text, sound direction, attribution.
# nadine_asr is the logic (no DDS); the adapter and main.cpp bind it to topics.

# WebRTC's VAD and echo canceller are optional: Debian's libwebrtc-audio-processing-dev (0.3)
# provides them (NADINE_HAVE_WEBRTC_APM; without it vad: webrtc and echo_cancel.mode: on fail at start).
pkg_check_modules(WEBRTC_APM QUIET IMPORTED_TARGET webrtc-audio-processing)

nadine_library(nadine_asr
  SOURCES src/asr_config.cpp src/asr_pipeline.cpp src/asr_backend.cpp src/pocketsphinx_backend.cpp
          src/http_transcription_backend.cpp src/energy_vad.cpp src/webrtc_vad.cpp src/endpointer.cpp
          src/resampler.cpp src/fft.cpp src/gcc_phat.cpp src/self_voice_gate.cpp src/speaker_attribution.cpp
          src/word_error_rate.cpp src/echo_canceller.cpp src/pitch_tracker.cpp src/end_of_turn.cpp
  DEPS nadine_common nadine_audio
  PRIVATE_DEPS nadine_http pocketsphinx_pc nlohmann_json::nlohmann_json)
if(WEBRTC_APM_FOUND)
  target_link_libraries(nadine_asr PRIVATE PkgConfig::WEBRTC_APM)
  target_compile_definitions(nadine_asr PRIVATE NADINE_HAVE_WEBRTC_APM)
endif()

nadine_unit_test(asr_test
  SOURCES test/endpoint_test.cpp test/self_voice_test.cpp test/gcc_phat_test.cpp test/dsp_test.cpp
          test/attribution_test.cpp test/config_test.cpp test/pocketsphinx_loop_test.cpp test/http_backend_test.cpp
          test/echo_cancel_test.cpp test/end_of_turn_test.cpp
  DEPS nadine_asr PkgConfig::HTTPLIB nlohmann_json::nlohmann_json)

nadine_executable(nadine-bench-asr
  SOURCES bench/bench_asr.cpp
  DEPS nadine_asr PkgConfig::HTTPLIB nlohmann_json::nlohmann_json)

# --- DDS binding (adapter + main); only the adapter includes vendor headers ---
if(TARGET nadine_dds)
  add_library(asr_bridge_adapter STATIC src/asr_adapter.cpp)
  target_include_directories(asr_bridge_adapter PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_compile_options(asr_bridge_adapter PRIVATE ${NADINE_WARNINGS})
  target_link_libraries(asr_bridge_adapter PUBLIC nadine_asr nadine_dds)

  nadine_executable(asr-bridge
    SOURCES main.cpp
    DEPS asr_bridge_adapter)

  nadine_dds_test(asr_dds_test
    SOURCES test/asr_dds_test.cpp
    DEPS asr_bridge_adapter nadine_dds_testing)
  add_dependencies(asr_dds_test asr-bridge)
endif()
