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
