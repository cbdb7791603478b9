# The Nadine rig: the animation channels that control/animation_frame carries, their normalised
# ranges and neutral values, plus the per-robot tuning of the animation engine (expression gains,
# viseme poses, gaze geometry). Owned by animation-engine; the actuator bridge maps these channel
# names to joints in configs/robots/nadine_joints.yaml.
#
# Values are normalised (expression.md §5.1): -1 … +1 with 0 = calibrated neutral; eyelids, jaw and
# the one-directional face channels 0 … 1 (0 = closed / relaxed). Every frame value stays inside
# [min, max] of its channel.
#
# Sign conventions (robot's point of view, bearings as perception reports them,
# bearing = atan((u - cx)/fx) > 0 for a face right of the image centre):
#   head_yaw / eye_yaw   + = toward positive bearing (robot's right)
#   head_pitch / eye_pitch + = up (positive elevation)
#   head_roll            + = tilt toward the robot's right shoulder
#   brow_left/right      + = raised (AU2 outer raise), - = lowered
#   brow_inner           + = inner raise (AU1), - = lowered and drawn together (AU4)
#   lid_left/right       0 = closed, 1 = wide open (AU5); neutral is the relaxed opening
#   lip_corner_*         + = up/out (AU12), - = down (AU15)
#   lip_pucker           + = rounded/protruded (visemes ou, oh, CH), - = drawn in
#   lip_stretch          + = spread/stretched (AU20, visemes ih, E, SS), - = pressed (AU23/24)
#   torso_lean           + = forward, - = back (withdraw)
#   arm_*_raise          0 = down, 1 = raised; hand_wave -1 … +1 = wrist side to side
rig:
  name: nadine
  # Measured actuator latency; the mouth leads the anchored audio by this much (expression.md §4).
  lip_lead_ms: 40
  channels:
    # name            min   max  neutral group  range_deg (for gaze) max_velocity (units/s)
    - {name: head_yaw,         min: -1.0, max: 1.0, neutral: 0.0,  group: neck,  range_deg: 60, max_velocity: 1.5}
    - {name: head_pitch,       min: -1.0, max: 1.0, neutral: 0.0,  group: neck,  range_deg: 30, max_velocity: 1.5}
    - {name: head_roll,        min: -1.0, max: 1.0, neutral: 0.0,  group: neck,  range_deg: 20, max_velocity: 1.5}
    - {name: eye_yaw,          min: -1.0, max: 1.0, neutral: 0.0,  group: eyes,  range_deg: 30, max_velocity: 12.0}
    - {name: eye_pitch,        min: -1.0, max: 1.0, neutral: 0.0,  group: eyes,  range_deg: 20, max_velocity: 12.0}
    - {name: lid_left,         min: 0.0,  max: 1.0, neutral: 0.75, group: lids}
    - {name: lid_right,        min: 0.0,  max: 1.0, neutral: 0.75, group: lids}
    - {name: brow_left,        min: -1.0, max: 1.0, neutral: 0.0,  group: face}
    - {name: brow_right,       min: -1.0, max: 1.0, neutral: 0.0,  group: face}
    - {name: brow_inner,       min: -1.0, max: 1.0, neutral: 0.0,  group: face}
    - {name: jaw_open,         min: 0.0,  max: 1.0, neutral: 0.0,  group: mouth}
    - {name: lip_corner_left,  min: -1.0, max: 1.0, neutral: 0.0,  group: mouth}
    - {name: lip_corner_right, min: -1.0, max: 1.0, neutral: 0.0,  group: mouth}
    - {name: lip_pucker,       min: -1.0, max: 1.0, neutral: 0.0,  group: mouth}
    - {name: lip_stretch,      min: -1.0, max: 1.0, neutral: 0.0,  group: mouth}
    - {name: cheek_raise,      min: 0.0,  max: 1.0, neutral: 0.0,  group: face}
    - {name: nose_wrinkle,     min: 0.0,  max: 1.0, neutral: 0.0,  group: face}
    - {name: torso_lean,       min: -1.0, max: 1.0, neutral: 0.0,  group: body, max_velocity: 0.8}
    - {name: arm_left_raise,   min: 0.0,  max: 1.0, neutral: 0.0,  group: body, max_velocity: 1.5}
    - {name: arm_right_raise,  min: 0.0,  max: 1.0, neutral: 0.0,  group: body, max_velocity: 1.5}
    - {name: hand_wave,        min: -1.0, max: 1.0, neutral: 0.0,  group: body, max_velocity: 4.0}

  # Facial action units as channel deltas at full strength (expression.md §5.7, EMFACS
  # prototypes). A channel's value = sum over active AUs of gain · weight · intensity^0.7.
  action_units:
    AU1:  {brow_inner: 0.7, brow_left: 0.15, brow_right: 0.15}       # inner brow raiser
    AU2:  {brow_left: 0.6, brow_right: 0.6}                           # outer brow raiser
    AU4:  {brow_inner: -0.5, brow_left: -0.35, brow_right: -0.35}     # brow lowerer
    AU5:  {lid_left: 0.25, lid_right: 0.25}                           # upper lid raiser
    AU6:  {cheek_raise: 0.7, lid_left: -0.12, lid_right: -0.12}       # cheek raiser
    AU7:  {lid_left: -0.3, lid_right: -0.3}                           # lid tightener
    AU9:  {nose_wrinkle: 0.8}                                         # nose wrinkler
    AU12: {lip_corner_left: 0.7, lip_corner_right: 0.7, lip_stretch: 0.15}  # lip corner puller
    AU14: {lip_corner_left: 0.35}                                     # dimpler (one-sided)
    AU15: {lip_corner_left: -0.6, lip_corner_right: -0.6}             # lip corner depressor
    AU16: {jaw_open: 0.1}                                             # lower lip depressor (via jaw)
    AU20: {lip_stretch: 0.6}                                          # lip stretcher
    AU23: {lip_stretch: -0.5, lip_pucker: -0.2}                       # lip tightener
    AU26: {jaw_open: 0.35}                                            # jaw drop

  # Emotion → action units with a weight; min_intensity gates an AU (AU6 only above 0.5).
  emotions:
    happiness: [{au: AU6, min_intensity: 0.5}, {au: AU12}]
    sadness:   [{au: AU1}, {au: AU4, weight: 0.4}, {au: AU15}, {au: AU7, weight: 0.4}]
    surprise:  [{au: AU1}, {au: AU2}, {au: AU5}, {au: AU26}]
    fear:      [{au: AU1}, {au: AU2}, {au: AU4, weight: 0.5}, {au: AU5}, {au: AU7, weight: 0.3},
                {au: AU20}, {au: AU26, weight: 0.4}]
    anger:     [{au: AU4}, {au: AU5, weight: 0.3}, {au: AU7}, {au: AU23}]
    disgust:   [{au: AU9}, {au: AU15}, {au: AU16}]
    contempt:  [{au: AU12, weight: 0.5}, {au: AU14}]
    neutral:   []

  # Viseme poses (expression.md §3 starting poses: jaw / round / spread), Meta viseme names.
  visemes:
    sil: {jaw_open: 0.0,  lip_pucker: 0.0, lip_stretch: 0.0}
    PP:  {jaw_open: 0.0,  lip_pucker: 0.0, lip_stretch: -0.3}
    FF:  {jaw_open: 0.15, lip_pucker: 0.0, lip_stretch: 0.2}
    TH:  {jaw_open: 0.2,  lip_pucker: 0.0, lip_stretch: 0.1}
    DD:  {jaw_open: 0.25, lip_pucker: 0.0, lip_stretch: 0.2}
    kk:  {jaw_open: 0.3,  lip_pucker: 0.0, lip_stretch: 0.1}
    CH:  {jaw_open: 0.2,  lip_pucker: 0.5, lip_stretch: 0.0}
    SS:  {jaw_open: 0.1,  lip_pucker: 0.0, lip_stretch: 0.4}
    nn:  {jaw_open: 0.2,  lip_pucker: 0.0, lip_stretch: 0.2}
    RR:  {jaw_open: 0.2,  lip_pucker: 0.4, lip_stretch: 0.0}
    aa:  {jaw_open: 0.8,  lip_pucker: 0.0, lip_stretch: 0.2}
    E:   {jaw_open: 0.5,  lip_pucker: 0.0, lip_stretch: 0.5}
    ih:  {jaw_open: 0.3,  lip_pucker: 0.0, lip_stretch: 0.6}
    oh:  {jaw_open: 0.55, lip_pucker: 0.7, lip_stretch: 0.0}
    ou:  {jaw_open: 0.25, lip_pucker: 1.0, lip_stretch: 0.0}
