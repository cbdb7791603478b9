# The demo robot: the embedded defaults, offline, plus the weather tool switched on with no network
# behind it (its URLs point at a closed local port), so the robot has to say it cannot reach it.
# sensor-gateway is not launched: the demo is the camera and the microphone (it publishes
# sensor/video_frame and sensor/audio_chunk as sensor-gateway would from real devices).
# nadine-demo replaces robot.data_dir with a fresh directory and passes --domain to every service.
robot:
  name: Nadine
  domain: 0
  data_dir: var/demo
  log_level: info

services:
  grace_ms: 3000
  launch:
    - llm-gateway
    - tool-hub
    - memory-store
    - affect-engine
    - agent
    - animation-engine
    - actuator-sim
    - actuator-bridge
    - vision
    - asr-bridge
    - dashboard

tools:
  weather:
    enabled: true
    geocoding_url: http://127.0.0.1:1
    forecast_url: http://127.0.0.1:1
    metno_url: http://127.0.0.1:1
    timeout_ms: 2000

agent:
  session_timeout_ms: 3000       # a visitor who walked away ends the session quickly in the demo
