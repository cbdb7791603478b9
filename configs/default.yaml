# The whole robot on its embedded defaults: offline, no API key, the actuator simulator.
# One section per component; each service reads its own and rejects keys it does not know.
# Environment overrides: NADINE__<section>__<key>=value (e.g. NADINE__affect__tick_ms=250);
# NADINE_DOMAIN, NADINE_DATA_DIR, NADINE_LLM_URL, OPENAI_API_KEY as the READMEs say.

robot:
  name: Nadine          # how the robot speaks of itself
  domain: 0             # DDS domain id; NADINE_DOMAIN overrides
  data_dir: var         # memory, face gallery, recordings; relative to the repository root
  log_level: info       # trace | debug | info | warn | error | off

# DDS Security and gRPC TLS (tools/security/README.md). A keystore made by `nadine security init DIR`
# turns both on for every service, each as its own identity; NADINE_KEYSTORE overrides. Empty: off
# (loopback-only DDS, plaintext gRPC on 127.0.0.1, as the embedded defaults are).
dds:
  keystore: ""          # relative paths are taken from the repository root
  vendor: fastdds       # fastdds | cyclonedds (common/dds/README.md); NADINE_DDS_VENDOR overrides

# What `nadine up` launches (executables in build/bin), in start order. A name that is not built
# is skipped with a message. An item may be {name, args: [...], restart: true|false}.
services:
  grace_ms: 5000        # SIGTERM, then SIGKILL after this long
  knowledge: knowledge  # loaded into memory-store after start (relative to this file); unchanged documents are skipped
  launch:
    - llm-gateway
    - tool-hub
    - memory-store
    - affect-engine
    - agent
    - animation-engine
    - actuator-sim
    - actuator-bridge
    - sensor-gateway
    - vision
    - asr-bridge
    - dashboard

# sensor-gateway (services/sensor-gateway/README.md): what the robot's camera and microphone are.
# Off on the embedded defaults: the demo and tests publish frames and speech themselves.
sensors:
  video:
    enabled: false
  audio:
    enabled: false
    kind: alsa          # the microphone once enabled; wav with `path:` plays a file
    echo:
      enabled: false      # wav/raw sources: mix the robot's own voice (speech/audio_out) in, as a room would
      gain: 0.5           # amplitude at the microphone, 1 = as played
      delay_ms: 30        # loudspeaker to microphone
      max_buffer_ms: 30000

# The vision service's section of configs/default.yaml (keys documented in services/vision/README.md).
vision:
  camera_id: -1              # process frames of this camera only (-1 = every camera)
  detection:
    detector: haar           # haar | lbp | dlib_hog | yunet
    cascade_path: ""         # "" = Debian's haarcascade_frontalface_default.xml / lbpcascade_frontalface.xml
    yunet_model: ""          # face_detection_yunet_2022mar.onnx; setting it selects YuNet
    scale_factor: 1.1
    min_neighbors: 3
    min_face_px: 36
    detect_width: 480
    yunet_score: 0.9
    full_frame_hz: 5         # full-frame searches per second; other frames search near the tracks
    contrast: clahe          # clahe | equalize | none (global equalisation misses faces on flat backgrounds)
    verify: dlib_hog         # dlib_hog | none: a cascade's new face must also be found by dlib's HOG detector
  tracking:
    iou_match: 0.25
    max_missed_ms: 1000
    confirm_hits: 2
    box_smoothing: 0.5
  identity:
    recognizer: lbph         # lbph | sface
    sface_model: ""          # face_recognition_sface_2021dec.onnx (needs detection.yunet_model)
    threshold: 0             # 0 = backend default (LBPH distance 85, SFace cosine 0.363)
    uncertain_threshold: 0   # 0 = backend default (LBPH 95, SFace 0.30)
    identify_hz: 10
    vote_window: 5
    votes_to_know: 3
    disagreements_to_drop: 5
    good_frames_to_enrol: 10
    samples_per_user: 8
    refresh_interval_s: 20
    min_face_px: 64
    min_sharpness: 20
    gallery_dir: vision/gallery  # relative to robot.data_dir; "" = memory only
  expression:
    enabled: true
    landmark_model: /usr/share/dlib/shape_predictor_68_face_landmarks.dat
    ferplus_model: ""        # emotion-ferplus-8.onnx; setting it replaces the landmark rules
    expression_hz: 5
    baseline_s: 2.5
    smoothing_s: 0.5
    change_frames: 3
  people:
    enabled: true
    person_hz: 2
    detect_width: 320
  camera:
    hfov_deg: 60
    vfov_deg: 0
    face_width_m: 0.15
  users:
    enter_frames: 3
    leave_ms: 3000
    move_deg: 10
    active_policy: speaking  # speaking | facing | closest
    speaker_match_deg: 15
    voice_hold_ms: 2000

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
    end_silence_ms: 600        # silence that ends the turn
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

# agent: the SoR-ReAct dialogue manager (services/agent/README.md). Every key is optional.
agent:
  robot_name: Nadine             # the persona's name ("Nadine" takes robot.name)
  role: a social robot who welcomes visitors, chats with them and answers their questions
  personality: warm, curious and a little playful; calm and patient
  built_by: Professor Nadia Magnenat-Thalmann's team at NTU Singapore and MIRALab, University of Geneva  # for "who made you?" (structured context only)
  llm_address: 127.0.0.1:50051   # llm-gateway
  tools_address: 127.0.0.1:50052 # tool-hub
  memory_address: 127.0.0.1:50053  # memory-store
  turn_budget_ms: 8000           # wall clock for a whole turn
  speculation_timeout_ms: 5000   # a tentative utterance's answer waits this long for confirmation, then is dropped
  llm_timeout_ms: 6000           # one LLM call
  contextualise_timeout_ms: 1500 # the question rewrite
  retrieve_timeout_ms: 1000      # Memory.Retrieve
  tool_timeout_ms: 4000          # one Tools.Invoke
  max_tool_calls: 3              # per user turn
  max_llm_calls: 4               # per user turn
  knowledge_k: 5                 # knowledge passages in the prompt
  episodic_k: 5                  # memories of this user in the prompt
  history_token_budget: 1500     # chat history, cut from the old end
  tool_mode: native              # native (OpenAI tools) | text (ReAct format in the prompt)
  single_system_message: false   # join persona and instructions for one-system chat templates
  use_tools: true                # ablations (paper §4): each off removes exactly its prompt block
  use_memory: true
  use_knowledge: true
  use_affect: true
  contextualise: auto            # question rewrite before retrieval: always | auto (only when the utterance refers back) | never
  journal_turns: 200             # turns kept in <data_dir>/agent_turns.jsonl, republished at start (0 = off)
  journal_max_age_s: 0           # republish only turns younger than this (0 = any age)
  session_timeout_ms: 30000      # a user gone this long ends the session
  greet_returning_users: true
  greet_new_users: true
  greeting_new: "Hello! I'm {robot}. What's your name?"
  greeting_returning: "Welcome back, {name}!"
  greeting_recall: "Last time you told me: \"{memory}\""
  gestures: [none, nod, wave, bow, shrug, head_tilt, head_shake, think]
  apology: Sorry, I couldn't work that out just now.
  timeout_apology: Sorry, I'm a bit slow right now. Could you say that again?

memory:
  data_dir: memory               # memory.db (SQLite WAL, the source of truth) + index/; relative: under robot.data_dir
  listen: 127.0.0.1:50053        # gRPC address of nadine.memory.v1.Memory
  embedder: hashed               # hashed (offline, default) | openai (OpenAI-compatible /v1/embeddings)
  hashed:
    dim: 512                     # projected dimension (16..2048)
    bucket_bits: 18              # feature-hashing buckets = 2^bits
    unigram_weight: 1.0
    bigram_weight: 0.0           # tuned on the LoCoMo dev split: bigrams added noise
    chargram_weight: 0.8
    chargram_min: 3
    chargram_max: 5
  openai:
    base_url: https://api.openai.com   # NADINE_EMBED_URL overrides; key from OPENAI_API_KEY
    model: text-embedding-3-small
    dim: 1536
    send_dimensions: false
    batch_size: 64
    max_attempts: 3
    timeout_ms: 30000
    retry_backoff_ms: 500
  k: 5                           # passages per kind when a request asks for 0
  min_candidates: 20             # each list (dense, BM25) gives max(min_candidates, candidate_factor*k)
  candidate_factor: 4
  fusion: linear                 # linear (min-max normalised scores) | rrf (reciprocal rank fusion)
  linear_dense_weight: 0.15      # linear fusion: weight of the dense score (dev-split tuned)
  rrf_k: 60                      # reciprocal rank fusion constant
  dense_weight: 1.0
  bm25_weight: 1.0
  bm25_rescore_below: 1000       # small spaces: BM25 re-scored in C++ with Lucene IDF
  lexical:                       # how those small spaces are re-scored (LoCoMo dev-split tuned)
    stemming: true               # Snowball english on query and text; stems also match as FTS5 prefixes
    message_weight: 0.5          # window score + this x its best single message's score (0: windows only)
    speaker_boost: 0.0           # messages spoken by a person the question names (measured: no gain)
    prf_docs: 0                  # RM3 pseudo-relevance feedback: feedback windows (0: off)
    prf_terms: 10
    prf_weight: 0.3
    synonym_weight: 0.0          # WordNet synonyms of the query words (0: off)
    wordnet_dir: /usr/share/wordnet   # Debian wordnet-base; read only when synonym_weight > 0
    time_boost: 0.0              # windows dated in the period a question names (measured: no gain)
    time_after_days: 31
  window_messages: 10            # five interactions per episodic segment
  overlap_messages: 2            # one interaction of overlap
  robot_name: Nadine
  session_idle_s: 600            # a session idle this long is closed (tail segment flushed)
  flush_sessions_on_close: true
  chunk_size: 1000               # knowledge splitter (code points)
  chunk_overlap: 200
  hnsw_threshold: 5000           # below: exact scan; above: HNSW
  hnsw_m: 16
  hnsw_ef_construction: 200
  hnsw_ef_search: 80
  snapshot_every: 256            # changes between index snapshots (and at shutdown)
  track_access: true             # refresh last_accessed of returned memories
  recency_decay_per_hour: 0.995
  rerank_relevance_weight: 3.0
  rerank_recency_weight: 0.5
  rerank_importance_weight: 2.0
  integrity_check: quick         # quick | full | off, at open

# llm-gateway: the `llm:` section (merged into configs/default.yaml by the lead).
llm:
  backend: auto               # auto | openai | reflex; auto = openai when NADINE_LLM_URL or OPENAI_API_KEY is set
  listen: 127.0.0.1:50051     # gRPC address of nadine.llm.v1.Llm
  fallback_to_reflex: true    # answer from the reflex brain when the LLM is unavailable
  openai:
    base_url: ""              # "" = NADINE_LLM_URL, else https://api.openai.com when a key is set
    api: chat_completions     # chat_completions (/v1/chat/completions) | ollama (native /api/chat, NDJSON)
    model: gpt-4o-mini        # NADINE_LLM_MODEL overrides
    embedding_model: text-embedding-3-small
    max_tokens_param: auto    # auto | max_tokens | max_completion_tokens (auto: the latter for api.openai.com)
    default_max_tokens: 512   # when a request sets none; 0 = send none
    send_tool_choice: true    # false for Ollama (it ignores tool_choice)
    send_parallel_tool_calls: true  # send "parallel_tool_calls": false along with tools
    single_system_message: false    # join system messages (chat templates that accept one)
    schema_with_tools: true   # send response_format together with tools
    include_usage: true       # stream_options.include_usage
    connect_timeout_ms: 2000
    first_token_timeout_ms: 10000
    idle_timeout_ms: 30000    # longest silence inside a stream
    total_timeout_ms: 60000
    call_budget_ms: 20000     # retries and their waits must fit in this
    max_retries: 2
    retry_initial_delay_ms: 500
    retry_max_delay_ms: 8000
    unusable_cooldown_ms: 60000  # after insufficient_quota or 401/403: go straight to the fallback this long
    jitter_seed: 1
  reflex:
    robot_name: Nadine
    embedding_dimension: 256
    stream_piece_chars: 16
    answer_min_confidence: 0.5  # share of a question a retrieved sentence must cover to be given as the answer

# tool-hub: the tools the agent may call. Every backend is off by default (each tool answers
# error "offline" at once); turn one on with one key, or all keyless ones with `online: true`.
tools:
  listen: 127.0.0.1:50052          # gRPC address serving nadine.tools.v1.Tools
  online: false                    # true: weather, wikipedia, web_search (DuckDuckGo), news all on
  contact: "https://github.com/nadine-robot/nadine; nadine-robot@example.org"  # in the User-Agent
  connect_timeout_ms: 2000
  max_body_bytes: 2097152          # responses over this are refused
  max_redirects: 3
  cache_entries: 256               # responses kept (per canonical request, TTL per backend)
  weather:
    enabled: false                 # Open-Meteo: non-commercial use only (see README)
    provider: open-meteo           # open-meteo | met-norway (forecast; geocoding stays Open-Meteo)
    geocoding_url: https://geocoding-api.open-meteo.com
    forecast_url: https://api.open-meteo.com
    metno_url: https://api.met.no
    default_days: 3                # when the model sends no `days` (1-7)
    timeout_ms: 4000               # the whole tool call
    cache_ttl_s: 900
    requests_per_minute: 60        # terms allow 600
  wikipedia:
    enabled: false
    rest_url: "https://{lang}.wikipedia.org/api/rest_v1"
    action_url: "https://{lang}.wikipedia.org/w/api.php"
    default_lang: en
    timeout_ms: 4000
    cache_ttl_s: 3600
    requests_per_second: 5
  web_search:
    enabled: false                 # DuckDuckGo Instant Answer (facts only) when nothing better is set
    searxng_url: ""                # private SearXNG with formats [html, json]; env NADINE_SEARXNG_URL
    brave_url: https://api.search.brave.com
    brave_api_key: ""              # env BRAVE_API_KEY
    duckduckgo_url: https://api.duckduckgo.com
    app_name: nadine_robot
    timeout_ms: 4000
    cache_ttl_s: 600
  news:
    enabled: false                 # GDELT DOC 2.0 + RSS feeds
    gdelt_url: https://api.gdeltproject.org
    gdelt: true
    gdelt_min_interval_s: 5        # GDELT asks for one request every 5 s
    rss_feeds: [https://feeds.bbci.co.uk/news/rss.xml]
    newsapi_url: https://newsapi.org
    newsapi_key: ""                # env NEWSAPI_KEY (free plan: development only)
    newsapi_country: us
    timeout_ms: 4000
    cache_ttl_s: 900

# affect-engine: personality, mood and emotion in PAD space (see services/affect-engine/README.md
# and ../shared/specs/affect-model.md §11). Every key is optional; these are the defaults.
affect:
  # The robot's Big-Five personality. With personality_scale ocean each trait is in [-1, 1]
  # (0 = average; N is neuroticism); `unit` takes questionnaire scores in [0, 1], `likert5` in [1, 5].
  personality_scale: ocean
  personality: {O: 0.4, C: 0.3, E: 0.6, A: 0.5, N: -0.2}

  profile: default              # default | alma_compat (alma_literal neuroticism and pull, alma_occ table)
  neuroticism_mode: stability   # stability (S = -N, Mehrabian) | alma_literal
  modulation: alma_congruent    # alma_congruent | alma | congruence | none
  pull_mode: geometric          # geometric | alma_literal
  pad_table: ekman_rm77         # ekman_rm77 | alma_occ
  decay_fn: linear              # linear | exponential | tanh
  kappa: 0.2                    # emotion influence of a personality trait
  max_baseline: 0.5             # cap of a personality baseline
  emotion_decay_ms: 20000       # life of a full-range linear emotion; a multiple of tick_ms
  tick_ms: 500                  # mood and decay period
  tanh_character: 0.2           # tanh decay shape
  exp_end_ratio: 0.004          # exponential decay: fraction of the range left at the last call
  mood_return_ms: 600000        # T: return time to the default mood (> 4500)
  mood_steps: 100               # S: steps per unit of mood movement
  default_mood_impact: 0.25     # ALMA MoodEngine constant
  return_ref_ms: 1800000        # ALMA MoodEngine scaling constant (c = 0.25 * 1800000 / (100 * T))
  snap_default: 0.006           # snap to the default mood below this per-axis distance
  snap_center: 0.001            # snap to the emotion centre below this per-axis distance
  lowest: 0.0001                # a step shorter than this on every axis does not move the mood
  eps_active: 1.0e-9            # an emotion is active while I - b exceeds this
  theta_p: 0.25                 # congruence mode: weight of the default mood
  theta_m: 0.25                 # congruence mode: weight of the current mood
  theta_c: 0.3                  # alma_congruent mode: weight of the congruence term
  congruence_weights: [1.0, 0.3, 0.3]  # alma_congruent mode: weights over (P, A, D)

  # Emotional contagion from the user's perceived emotion (perception/user_state). Off by default.
  contagion:
    enabled: false
    gain: 0.3                   # event intensity = gain * perceived confidence
    min_confidence: 0.5         # perceived emotions below this confidence are ignored
    min_interval_ms: 5000       # at most one contagion event per interval

  publish_period_ms: 500        # affect/state is published on every change and at least this often (2 Hz)
  state_file: ""                # keep the mood and emotions between runs in this file (relative to robot.data_dir); "" = off

# animation-engine configuration (merged into configs/default.yaml by the lead). Every key is
# optional; the values shown are the defaults.
animation:
  rig_file: configs/robots/nadine.yaml   # channels, ranges, neutral, AU gains, viseme poses (relative to the project root)
  gestures_dir: configs/gestures         # every *.yaml there holds `clips:`
  tick_hz: 50                            # frame rate: 50 (hobby servos) or 100 (Dynamixel); 10..200
  seed: 1                                # seeds every random draw (blinks, gaze, gesture choice)
  realtime_priority: 0                   # > 0: frame loop under SCHED_FIFO at this priority (needs CAP_SYS_NICE)
  speech:
    voice: en-us                         # espeak-ng voice
    rate_wpm: 175                        # words per minute at a neutral mood, 80..450
    pitch: 50                            # 0..100
    pitch_range: 50                      # 0..100
    volume: 100                          # 0..200
    rate_arousal_gain: 0.15              # rate × (1 + gain·arousal): a low-arousal mood speaks slower
    pitch_arousal_gain: 8.0              # pitch + gain·arousal
    pitch_pleasure_gain: 4.0             # pitch + gain·pleasure
    chunk_ms: 20                         # speech/audio_out chunk length
    prebuffer_ms: 60                     # chunks are handed out this long before their play time
    interrupt_fade_ms: 100               # barge-in: audio ramps to silence within this (≤ 200)
    espeak_data_path: ""                 # empty: the system's espeak-ng-data
    max_text_chars: 4000                 # longer segments are rejected
    interrupt_on_listening: true         # agent_status → listening while speaking = barge-in
    replace_on_new_response: true        # a new response_id cuts the one being spoken
  lip_sync:
    jaw_time_constant_ms: 25             # critically damped jaw filter (1/ω)
    lip_time_constant_ms: 20             # first-order lip filter
    anticipation_ms: 30                  # targets taken this far ahead (co-articulation)
    min_closure_ms: 40                   # bilabial closure held at least this long
    release_ms: 150                      # layer fade-out after the last utterance
    interrupt_fade_ms: 100               # barge-in: mouth to rest and layer released within this
  expression:
    onset_ms: 300                        # 200–500 ms
    offset_ms: 500                       # 300–800 ms
    hold_max_ms: 4000                    # then relax to sustain_level until re-triggered
    sustain_level: 0.4
    intensity_exponent: 0.7              # channel = gain · intensity^exponent
    retrigger_delta: 0.15                # an intensity rise this large restarts the onset
    mood_corner_gain: 0.15               # mood pleasure → lip corners
    mood_lid_gain: 0.1                   # mood arousal → upper lids
  gestures:
    amplitude_intensity_gain: 0.4        # amplitude × (1 + gain·(intensity − 0.5))
    amplitude_arousal_gain: 0.3          # amplitude × (1 + gain·arousal)
    min_prep_scale: 0.7                  # stroke alignment may compress the preparation to this
    interrupt_fade_ms: 200
  gaze:
    lognormal_sigma: 0.4
    listen_look_mean_s: 3.5              # listening: look at the user 2–7 s
    listen_look_min_s: 2.0
    listen_look_max_s: 7.0
    listen_avert_mean_s: 0.9             # … with aversions of 0.5–1.5 s
    listen_avert_min_s: 0.5
    listen_avert_max_s: 1.5
    speak_look_mean_s: 1.5               # speaking: looks of 1–2 s
    speak_look_min_s: 1.0
    speak_look_max_s: 2.0
    speak_avert_mean_s: 1.8              # … and aversions of 1–3 s
    speak_avert_min_s: 1.0
    speak_avert_max_s: 3.0
    turn_start_avert_mean_s: 1.2         # look away when taking the turn
    turn_end_look_ms: 800                # look at the user for the end of the turn
    think_avert_mean_s: 2.0              # thinking: aversions up/sideways of 1–3 s
    think_avert_min_s: 1.0
    think_avert_max_s: 3.0
    avert_yaw_min_deg: 8.0
    avert_yaw_max_deg: 18.0
    avert_pitch_min_deg: -6.0
    avert_pitch_max_deg: 8.0
    think_pitch_min_deg: 8.0
    think_pitch_max_deg: 15.0
    scan_yaw_deg: 25.0                   # idle scan (no user) fixation spread
    scan_pitch_deg: 8.0
    scan_fixation_mean_s: 0.6
    scan_fixation_min_s: 0.3
    scan_fixation_max_s: 1.0
    micro_saccade_deg: 0.4               # fixational jitter while looking at the user
    micro_interval_mean_s: 0.8
    saccade_ms_per_deg: 2.2              # saccade duration = 2.2 ms/deg + 21 ms
    saccade_base_ms: 21.0
    head_threshold_yaw_deg: 15.0         # the head follows shifts beyond this
    head_threshold_pitch_deg: 10.0
    head_share: 0.75                     # … covering this share of the gap
    head_time_constant_ms: 180           # head dynamics (the rig's max_velocity also applies)
    blink_shift_deg: 25.0                # gaze shifts this large blink …
    blink_shift_probability: 0.5         # … with this probability
  idle:
    breathing_rate_bpm: 15               # at arousal 0 (12–20 at rest)
    breathing_arousal_gain: 0.3          # rate and amplitude × (1 + gain·arousal)
    breathing_torso_amplitude: 0.04
    breathing_head_amplitude: 0.015
    micro_amplitude: 0.006               # head drift standard deviation (normalised)
    micro_time_constant_s: 1.5
    blink_rate_conversation_per_min: 26  # Bentivoglio et al. 1997
    blink_rate_rest_per_min: 17
    blink_rate_concentrating_per_min: 4.5
    blink_interval_sigma: 0.5            # log-normal inter-blink intervals
    blink_min_interval_ms: 250
    blink_close_ms: 60                   # closing is faster than opening
    blink_hold_ms: 30
    blink_open_ms: 110
  thinking:                              # agent status thinking: confirmed end of turn -> first word
    backchannel_after_ms: 700            # after a statement, an answer this late gets a small nod; 0 = never
    backchannel_category: agreement      # gesture clips of this category (configs/gestures)
    backchannel_intensity: 0.0           # 0 = the smallest amplitude scaling of the clip

# actuator-bridge (services/actuator-bridge/README.md). The joints themselves are in rig_file.
actuators:
  rig_file: configs/robots/nadine_joints.yaml  # channels → joints; relative to the repository root
  tick_hz: 50                  # control loop rate (its own timer, not frame arrival)
  state_hz: 25                 # control/actuator_state publish rate
  hold_after_ms: 60            # no valid frame this long: hold the last limited position
  safe_after_ms: 200           # no valid frame this long: ease to the safe pose, fault "frames_lost"
  safe_velocity: 0.5           # normalised units/s cap while easing to the safe pose or to neutral
  estop_mode: hold             # hold (stop, stay powered) | relax (no pulses / torque off)
  estop_resume: fresh_frame    # after release: fresh_frame (first new frame) | explicit (enable call)
  reconnect_min_ms: 100        # first retry after a controller disappears
  reconnect_max_ms: 2000       # back-off ceiling
  write_timeout_ms: 5          # a write that cannot finish in this time is a bus fault
  deactivate_timeout_ms: 2000  # longest ramp to the safe pose at shutdown before the power goes off
  realtime_priority: 0         # > 0: servo loop under SCHED_FIFO at this priority (needs CAP_SYS_NICE)

# dashboard: the robot's state in a browser (see services/dashboard/README.md). Every key is
# optional; these are the defaults.
dashboard:
  listen: 127.0.0.1:8080        # loopback host:port of the page, /api/state and /events; port 0 = any free port
  max_chat_lines: 200           # conversation entries kept
  max_mood_points: 600          # mood samples kept for the plot (at mood_sample_ms: 2.5 min)
  mood_sample_ms: 250           # at most one mood sample per interval
  max_events: 1000              # incremental events kept for SSE clients that lag (then: a fresh snapshot)
  face_event_ms: 33             # face channel events at most this often (~30 Hz)
  rate_window_ms: 5000          # sliding window of the topic rates
  max_rate_samples: 2000        # arrival stamps kept per topic
  heartbeat_timeout_ms: 2000    # a service silent for this long is shown down
  max_users: 64                 # people remembered (absent ones are dropped first)
  health_period_ms: 1000        # period of the health/topic-rate event
  max_retrieved_chars: 8000     # a longer retrieved_json is cut (and shown as text)
