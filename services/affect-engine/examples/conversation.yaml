# A three-minute conversation for `nadine affect simulate`: a friendly host (the default
# personality of config.yaml) is greeted, insulted twice, apologised to, entertained, then left
# alone so the return to the default mood shows. Run:
#   nadine affect simulate services/affect-engine/examples/conversation.yaml --plot mood.png
personality: {O: 0.4, C: 0.3, E: 0.6, A: 0.5, N: -0.2}
settings: {}            # any model setting of the spec (§11) by its name; defaults otherwise
tick_ms: 500
until_ms: 180000
events:
  - {t_ms: 2000, emotion: happiness, intensity: 0.7, cause: user-1}    # "Hello Nadine!"
  - {t_ms: 9000, emotion: neutral, intensity: 0.0, cause: user-1}      # small talk
  - {t_ms: 15000, emotion: surprise, intensity: 0.5, cause: user-1}    # unexpected question
  - {t_ms: 24000, emotion: anger, intensity: 0.8, cause: user-1}       # an insult
  - {t_ms: 29000, emotion: anger, intensity: 0.9, cause: user-1}       # another one
  - {t_ms: 36000, emotion: disgust, intensity: 0.6, cause: user-1}
  - {t_ms: 45000, emotion: sadness, intensity: 0.6, cause: user-1}     # the user tells a sad story
  - {t_ms: 60000, emotion: happiness, intensity: 0.6, cause: user-1}   # apology accepted
  - {t_ms: 66000, emotion: happiness, intensity: 0.8, cause: user-2}   # a joke from a second user
  - {t_ms: 75000, emotion: fear, intensity: 0.4, cause: user-2}        # a loud noise
