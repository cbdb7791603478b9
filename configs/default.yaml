# The whole robot on its embedded defaults: offline, no API key, the actuator simulator.
# One section per component; each service reads its own and rejects keys it does not know.
# Environment overrides: NADINE__<section>__<key>=value (e.g. NADINE__affect__tick_ms=250);
# NADINE_DOMAIN, NADINE_DATA_DIR, NADINE_LLM_URL, OPENAI_API_KEY as the READMEs say.

robot:
  name: Nadine          # how the robot speaks of itself
  domain: 0             # DDS domain id; NADINE_DOMAIN overrides
  data_dir: var         # memory, face gallery, recordings; relative to the repository root
  log_level: info       # trace | debug | info | warn | error | off

# What `nadine up` launches (executables in build/bin), in start order. A name that is not built
# is skipped with a message. An item may be {name, args: [...], restart: true|false}.
services:
  grace_ms: 5000        # SIGTERM, then SIGKILL after this long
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
