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
