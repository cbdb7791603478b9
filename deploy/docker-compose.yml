# The mesh as one container per executable (deploy/Dockerfile builds the image).
#   docker compose -f deploy/docker-compose.yml up
# Host networking so DDS discovery works as on bare metal; the default DDS profile stays
# loopback-only, so every service must run on this one host. For several hosts, mount and select
# deploy/dds/fastdds_lan.xml (FASTRTPS_DEFAULT_PROFILES_FILE) on purpose.
# API keys come from the environment of `docker compose`, never from this file.
x-nadine: &nadine
  image: nadine:latest
  network_mode: host
  ipc: host                        # Fast DDS shared-memory transport between containers
  restart: unless-stopped
  volumes:
    - nadine-data:/var/lib/nadine
  environment:
    NADINE_DOMAIN: "0"
    NADINE_DATA_DIR: /var/lib/nadine

services:
  llm-gateway:
    <<: *nadine
    entrypoint: ["/opt/nadine/bin/llm-gateway", "--config", "/opt/nadine/configs/default.yaml"]
    environment:
      NADINE_DOMAIN: "0"
      NADINE_DATA_DIR: /var/lib/nadine
      NADINE_LLM_URL: ${NADINE_LLM_URL:-}
      OPENAI_API_KEY: ${OPENAI_API_KEY:-}
  tool-hub:
    <<: *nadine
    entrypoint: ["/opt/nadine/bin/tool-hub", "--config", "/opt/nadine/configs/default.yaml"]
    environment:
      NADINE_DOMAIN: "0"
      NADINE_DATA_DIR: /var/lib/nadine
      NADINE_SEARXNG_URL: ${NADINE_SEARXNG_URL:-}
  memory-store:
    <<: *nadine
    entrypoint: ["/opt/nadine/bin/memory-store", "--config", "/opt/nadine/configs/default.yaml"]
  affect-engine:
    <<: *nadine
    entrypoint: ["/opt/nadine/bin/affect-engine", "--config", "/opt/nadine/configs/default.yaml"]
  agent:
    <<: *nadine
    entrypoint: ["/opt/nadine/bin/agent", "--config", "/opt/nadine/configs/default.yaml"]
  animation-engine:
    <<: *nadine
    entrypoint: ["/opt/nadine/bin/animation-engine", "--config", "/opt/nadine/configs/default.yaml"]
  actuator-bridge:
    <<: *nadine
    entrypoint: ["/opt/nadine/bin/actuator-bridge", "--config", "/opt/nadine/configs/default.yaml"]
    devices:
      - /dev/ttyACM0:/dev/ttyACM0  # the servo controller; remove to run on the simulator
  sensor-gateway:
    <<: *nadine
    entrypoint: ["/opt/nadine/bin/sensor-gateway", "--config", "/opt/nadine/configs/default.yaml"]
  vision:
    <<: *nadine
    entrypoint: ["/opt/nadine/bin/vision", "--config", "/opt/nadine/configs/default.yaml"]
  asr-bridge:
    <<: *nadine
    entrypoint: ["/opt/nadine/bin/asr-bridge", "--config", "/opt/nadine/configs/default.yaml"]

  dashboard:
    <<: *nadine
    entrypoint: ["/opt/nadine/bin/dashboard", "--config", "/opt/nadine/configs/default.yaml"]

volumes:
  nadine-data:
