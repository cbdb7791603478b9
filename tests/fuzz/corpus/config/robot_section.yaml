robot:
  name: Nadine          # how the robot speaks of itself
  domain: 0             # DDS domain id; NADINE_DOMAIN overrides
  data_dir: var         # memory, face gallery, recordings; relative to the repository root
  log_level: info       # trace | debug | info | warn | error | off

