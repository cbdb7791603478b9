# Gesture and pose clips of the Nadine robot (expression.md §5.8). Owned by animation-engine.
#
# Each clip: name, the interaction categories it serves (dialogue/robot_response.category, or the
# clip name in its `gesture` field), keyframes per channel as [ms, value] with absolute channel
# values (the rig's normalised units, inside each channel's range), smoothstep easing between
# keys. The clip plays as an override on the gesture layer, masked to its channels, and fades in
# from the current output (blend_in_ms) and out (blend_out_ms). sync.stroke is the BML stroke the
# engine lands on a word onset (default: half the duration). min_gap_ms avoids back-to-back
# repeats. Amplitudes scale with emotion intensity and arousal at play time.
#
# Head channels here are the neck's own motion; gaze adds its head turn on top (additive), so a
# nod or a shake happens around wherever the robot is looking.
clips:
  - name: greeting_nod_wave
    categories: [greeting]
    sync: {stroke: 450}
    min_gap_ms: 5000
    channels:
      head_pitch:       [[0, 0.0], [250, -0.25], [450, 0.05], [700, 0.0]]
      arm_right_raise:  [[0, 0.0], [400, 0.8], [1700, 0.8], [2200, 0.0]]
      hand_wave:        [[0, 0.0], [500, 0.0], [750, 0.5], [1000, -0.5], [1250, 0.5], [1500, -0.5], [1750, 0.0]]
      lip_corner_left:  [[0, 0.0], [400, 0.35], [1800, 0.35], [2200, 0.0]]
      lip_corner_right: [[0, 0.0], [400, 0.35], [1800, 0.35], [2200, 0.0]]

  - name: greeting_nod_open_palm
    categories: [greeting]
    sync: {stroke: 400}
    min_gap_ms: 5000
    channels:
      head_pitch:       [[0, 0.0], [250, -0.22], [450, 0.04], [650, 0.0]]
      arm_left_raise:   [[0, 0.0], [400, 0.45], [1200, 0.45], [1600, 0.0]]
      lip_corner_left:  [[0, 0.0], [350, 0.3], [1300, 0.3], [1600, 0.0]]
      lip_corner_right: [[0, 0.0], [350, 0.3], [1300, 0.3], [1600, 0.0]]

  - name: farewell_nod_wave
    categories: [farewell, goodbye]
    sync: {stroke: 400}
    min_gap_ms: 5000
    channels:
      head_pitch:       [[0, 0.0], [250, -0.2], [450, 0.0]]
      arm_right_raise:  [[0, 0.0], [450, 0.75], [2000, 0.75], [2500, 0.0]]
      hand_wave:        [[0, 0.0], [550, 0.0], [800, 0.5], [1050, -0.5], [1300, 0.5], [1550, -0.5], [1800, 0.5], [2050, 0.0]]
      lip_corner_left:  [[0, 0.0], [400, 0.25], [2100, 0.25], [2500, 0.0]]
      lip_corner_right: [[0, 0.0], [400, 0.25], [2100, 0.25], [2500, 0.0]]

  - name: compliment_bow
    categories: [compliment, thanks, gratitude]
    sync: {stroke: 500}
    min_gap_ms: 4000
    channels:
      head_pitch:       [[0, 0.0], [500, -0.35], [900, -0.35], [1400, 0.0]]
      torso_lean:       [[0, 0.0], [500, 0.25], [900, 0.25], [1400, 0.0]]
      lip_corner_left:  [[0, 0.0], [400, 0.35], [1200, 0.35], [1500, 0.0]]
      lip_corner_right: [[0, 0.0], [400, 0.35], [1200, 0.35], [1500, 0.0]]

  - name: agreement_nods
    categories: [agreement, affirmation, request, yes]
    sync: {stroke: 250}
    min_gap_ms: 2000
    channels:
      head_pitch: [[0, 0.0], [250, -0.18], [450, 0.04], [650, -0.15], [850, 0.03], [1050, 0.0]]

  - name: disagreement_shake
    categories: [disagreement, negation, refusal, no]
    sync: {stroke: 300}
    min_gap_ms: 2000
    channels:
      head_yaw: [[0, 0.0], [300, 0.18], [600, -0.18], [900, 0.15], [1200, -0.1], [1450, 0.0]]

  - name: question_tilt
    categories: [question]
    sync: {stroke: 400}
    min_gap_ms: 3000
    channels:
      head_roll:  [[0, 0.0], [400, 0.35], [1600, 0.35], [2000, 0.0]]
      brow_left:  [[0, 0.0], [350, 0.45], [1600, 0.45], [2000, 0.0]]
      brow_right: [[0, 0.0], [350, 0.45], [1600, 0.45], [2000, 0.0]]

  - name: explaining_beats
    categories: [explaining, narrating, information, small_talk, statement, answer]
    sync: {stroke: 300}
    min_gap_ms: 1500
    channels:
      head_pitch:     [[0, 0.0], [300, -0.08], [500, 0.0], [900, -0.06], [1100, 0.0]]
      arm_left_raise: [[0, 0.0], [300, 0.2], [600, 0.1], [900, 0.2], [1300, 0.0]]

  - name: reference_point
    categories: [reference, deictic]
    sync: {stroke: 500}
    min_gap_ms: 3000
    channels:
      arm_right_raise: [[0, 0.0], [500, 0.55], [1500, 0.55], [1900, 0.0]]
      head_pitch:      [[0, 0.0], [500, -0.05], [1500, -0.05], [1900, 0.0]]

  - name: thinking_chin
    categories: [thinking, tool_call]
    sync: {stroke: 600}
    min_gap_ms: 6000
    channels:
      arm_left_raise: [[0, 0.0], [600, 0.65], [2400, 0.65], [3000, 0.0]]
      head_roll:      [[0, 0.0], [600, -0.15], [2400, -0.15], [3000, 0.0]]
      brow_inner:     [[0, 0.0], [500, -0.25], [2500, -0.25], [3000, 0.0]]

  - name: insult_withdraw
    categories: [insult, hostility, rude]
    sync: {stroke: 400}
    min_gap_ms: 3000
    interruptible: false
    channels:
      torso_lean: [[0, 0.0], [400, -0.35], [2000, -0.3], [2600, 0.0]]
      head_pitch: [[0, 0.0], [400, 0.15], [2000, 0.12], [2600, 0.0]]

  - name: apology_lower_head
    categories: [apology, sympathy, sorry]
    sync: {stroke: 500}
    min_gap_ms: 3000
    channels:
      head_pitch: [[0, 0.0], [500, -0.25], [1800, -0.25], [2300, 0.0]]
      brow_inner: [[0, 0.0], [500, 0.35], [1800, 0.35], [2300, 0.0]]
      lip_corner_left:  [[0, 0.0], [500, -0.15], [1800, -0.15], [2300, 0.0]]
      lip_corner_right: [[0, 0.0], [500, -0.15], [1800, -0.15], [2300, 0.0]]
