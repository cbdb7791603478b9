# asr-bridge: the asr: section (merged into configs/default.yaml). Every key shows its default.
asr:
  backend: pocketsphinx        # pocketsphinx (offline) | http (OpenAI-compatible) | text (typed input only)
  mic_id: -1                   # listen to this microphone (sensor/audio_chunk key) only; -1 = the first one heard
  asr_channel: -1              # channel fed to VAD and ASR; -1 = mean of all channels
  vad: energy                  # energy | webrtc (needs libwebrtc-audio-processing-dev at build time)
  webrtc_likelihood: 1         # webrtc only: 0 fewest false alarms .. 3 fewest clipped words
  partial_interval_ms: 200     # partial transcripts (is_final false) this often; 0 = none
  energy:
    start_margin_db: 12.0      # a frame this far above the noise floor starts speech
    continue_margin_db: 6.0    # and this far keeps it going
    min_speech_dbfs: -50.0     # never speech below this level
    floor_rise_db_per_s: 2.0   # noise floor follows rising noise this fast (it falls at once)
    initial_floor_dbfs: -60.0
    lowest_floor_dbfs: -90.0
  endpoint:
    frame_ms: 20               # VAD frame: 10, 20 or 30
    onset_ms: 100              # continuous speech needed to open a turn
    preroll_ms: 300            # audio kept from before the onset
    end_silence_ms: 600        # silence that ends the turn in fixed mode
    mode: fixed                # fixed (end_silence_ms) | adaptive (the silence follows text, pitch and rate)
    speculative: false         # at decide_after_ms of silence publish a tentative final (confirmed or cancelled later)
    decide_after_ms: 160       # the end-of-turn cues are read after this much silence
    complete_silence_ms: 200   # adaptive: complete sentence/question and a pitch that agrees
    neutral_silence_ms: 500    # adaptive: complete text but a level pitch, or nothing to go by
    incomplete_silence_ms: 1100  # adaptive: trailing "and", "so", "because", "um", "the", "to", ...
    max_silence_ms: 2000       # adaptive: never more (after the rate scaling)
    rate:
      reference_syllables_per_s: 4.0  # silence x reference / the speaker's rate ...
      min_factor: 0.8          # ... bounded below
      max_factor: 1.5          # ... and above
      smoothing: 0.3           # weight of the newest turn in the speaker's running rate
    pitch:
      min_hz: 70.0             # YIN search range
      max_hz: 400.0
      yin_threshold: 0.15      # YIN's absolute threshold
      window_ms: 400           # voiced stretch before the pause whose pitch trend counts
      min_voiced_ms: 120       # less voiced audio than this: no verdict
      falling_st_per_s: -4.0   # slope at or below this: falling
      rising_st_per_s: 4.0     # at or above this: rising; between: level
    min_utterance_ms: 300      # shorter speech is noise: no recognition
    max_utterance_ms: 15000    # a turn is cut here
  self_voice:
    enabled: true              # ignore audio while speech/robot_speech says the robot talks
    tail_ms: 300               # and this long after it finished (echo, playback latency)
    lead_ms: 200               # a turn opened this shortly before "started" was the robot's voice
    max_gate_ms: 30000         # reopen if "finished" never arrives
    barge_in_margin_db: 10.0   # with echo cancellation: gated audio must be this much louder to be speech
  echo_cancel:
    mode: auto                 # auto (on when built with webrtc-audio-processing) | on (required) | off (gating only)
    suppression: low           # low | moderate | high: residual-echo suppression vs. the user's voice over the robot
    align: stamps              # stamps: robot audio meets the mic audio of its play time (same host) | arrival: in arrival order
    stream_delay_ms: 0         # loudspeaker-to-microphone delay hint; delay_agnostic estimates the real one
    delay_agnostic: true       # WebRTC finds the (unknown, drifting) delay itself
    extended_filter: true      # 128 ms echo tail instead of 48 ms
    max_far_end_ms: 1000       # robot audio (speech/audio_out) queued at most; the oldest is dropped
    far_end_active_dbfs: -60.0 # robot audio above this counts as audible (ERLE, convergence)
    min_erle_db: 12.0          # barge-in only once ~1 s of the robot's voice was cancelled this well
  direction:
    enabled: true              # GCC-PHAT when chunks have both channels below
    left_channel: 0            # the microphone on the robot's left (direction_deg + = left)
    right_channel: 1
    mic_spacing_m: 0.20
    speed_of_sound_m_s: 343.0
    min_hz: 300.0
    max_hz: 4000.0
    interpolation: 8           # sub-sample lag resolution (zero-padded inverse FFT)
    min_peak_ratio: 3.0        # below this peak-over-mean no direction is reported
    offset_deg: 0.0            # added to align with the camera's bearing
    flip: false                # the pair is mounted right-to-left
  attribution:
    bearing_tolerance_deg: 15.0  # a face this close to the voice direction is the speaker
    faces_timeout_ms: 2000       # faces older than this are forgotten
    unseen_speaker_id: ""        # user_id for a voice from where no face is
  pocketsphinx:
    model_dir: /usr/share/pocketsphinx/model/en-us
    hmm: ""                    # "" = <model_dir>/en-us
    lm: ""                     # "" = <model_dir>/en-us.lm.bin
    dict: ""                   # "" = <model_dir>/cmudict-en-us.dict
    jsgf: ""                   # a JSGF grammar instead of the language model
    extra_dict: ""             # project words: "word PH O NES" per line
    fwdflat: false             # second decoding pass at end of turn: ~8x the end-of-turn delay
  http:
    url: ""                    # "" = $NADINE_ASR_URL, else http://127.0.0.1:8080 (whisper.cpp server)
    api_key_env: OPENAI_API_KEY  # the key is read from this variable and never logged
    model: whisper-1
    language: en               # "" = let the server detect it
    prompt: ""
    response_format: json      # json | verbose_json | text
    timeout_ms: 10000
    connect_timeout_ms: 2000
    fallback: pocketsphinx     # pocketsphinx | none: used when a request fails
    fallback_confidence: 0.3   # fallback results report at most this confidence
