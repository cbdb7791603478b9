# The robot in containers. Two profiles (docker-compose 1.28+ / docker compose v2):
#
#   docker-compose -f deploy/docker-compose.yml --profile single up       # one host (as before)
#   docker-compose -f deploy/docker-compose.yml --profile three-host up   # three hosts, one network
#
# The image: deploy/docker/build_image.sh (from build/bin, on a base image made with debootstrap;
# no registry) or `docker build -f deploy/Dockerfile -t nadine .` (multi-stage, compiles).
# API keys come from the environment of docker-compose, never from this file.
#
# single: one container per executable, host networking, the default loopback-only DDS profile:
# every service on this one host, as `nadine up` runs them.
#
# three-host: three containers, each a host with its own address, IPC and /dev/shm, running
# `nadine up --only <its services>` (deploy/README.md: which service on which host):
#   perception 10.213.80.11  sensor-gateway, vision, asr-bridge
#   brain      10.213.80.12  llm-gateway, tool-hub, memory-store, affect-engine, agent
#   body       10.213.80.13  animation-engine, actuator-sim, actuator-bridge, dashboard
# on the network `robot`, `internal: true`: no gateway, no route out, so no packet leaves the
# machine. DDS crosses the hosts with the LAN profile bound to each host's address
# (nadine-lan-host); gRPC servers listen on brain's address and every host is told it.
# The demo robot config (configs/demo/robot.yaml: offline, the weather tool with no network),
# so `nadine-demo --text --launch none` run on perception talks to it:
#   docker-compose -f deploy/docker-compose.yml --profile three-host exec perception \
#     nadine-lan-host nadine-demo --text --once --launch none
# NADINE_KEYSTORE (DDS Security and gRPC TLS) is passed on when set.

x-single: &single
  image: nadine:latest
  profiles: [single]
  network_mode: host
  restart: unless-stopped
  volumes:
    - nadine-data:/var/lib/nadine
  environment: &single-env
    NADINE_DOMAIN: "0"
    NADINE_DATA_DIR: /var/lib/nadine

x-host-env: &host-env
  NADINE_DOMAIN: "0"
  NADINE_DATA_DIR: /var/lib/nadine
  NADINE_KEYSTORE: ${NADINE_KEYSTORE:-}
  # The robot's hosts: DDS discovery announces to them by unicast (deploy/dds/fastdds_lan.xml).
  NADINE_LAN_PEERS: "10.213.80.11 10.213.80.12 10.213.80.13"
  NADINE__llm__listen: 10.213.80.12:50051
  NADINE__tools__listen: 10.213.80.12:50052
  NADINE__memory__listen: 10.213.80.12:50053
  NADINE__agent__llm_address: 10.213.80.12:50051
  NADINE__agent__tools_address: 10.213.80.12:50052
  NADINE__agent__memory_address: 10.213.80.12:50053

x-host: &host
  image: nadine:latest
  profiles: [three-host]
  restart: "no"
  init: true
  stop_grace_period: 15s
  # The keystore (nadine security init DIR --host-address 10.213.80.11 ...): NADINE_KEYSTORE_DIR on
  # this machine, /keystore in every container (set NADINE_KEYSTORE=/keystore to turn it on).
  volumes:
    - ${NADINE_KEYSTORE_DIR:-/nonexistent-nadine-keystore}:/keystore:ro

services:
  # ---------------------------------------------------------------- single: one host
  llm-gateway:
    <<: *single
    entrypoint: ["/opt/nadine/bin/llm-gateway", "--config", "/opt/nadine/configs/default.yaml"]
    environment:
      <<: *single-env
      NADINE_LLM_URL: ${NADINE_LLM_URL:-}
      OPENAI_API_KEY: ${OPENAI_API_KEY:-}
  tool-hub:
    <<: *single
    entrypoint: ["/opt/nadine/bin/tool-hub", "--config", "/opt/nadine/configs/default.yaml"]
    environment:
      <<: *single-env
      NADINE_SEARXNG_URL: ${NADINE_SEARXNG_URL:-}
  memory-store:
    <<: *single
    entrypoint: ["/opt/nadine/bin/memory-store", "--config", "/opt/nadine/configs/default.yaml"]
  affect-engine:
    <<: *single
    entrypoint: ["/opt/nadine/bin/affect-engine", "--config", "/opt/nadine/configs/default.yaml"]
  agent:
    <<: *single
    entrypoint: ["/opt/nadine/bin/agent", "--config", "/opt/nadine/configs/default.yaml"]
  animation-engine:
    <<: *single
    entrypoint: ["/opt/nadine/bin/animation-engine", "--config", "/opt/nadine/configs/default.yaml"]
  actuator-bridge:
    <<: *single
    entrypoint: ["/opt/nadine/bin/actuator-bridge", "--config", "/opt/nadine/configs/default.yaml"]
    devices:
      - /dev/ttyACM0:/dev/ttyACM0  # the servo controller; remove to run on the simulator
  sensor-gateway:
    <<: *single
    entrypoint: ["/opt/nadine/bin/sensor-gateway", "--config", "/opt/nadine/configs/default.yaml"]
  vision:
    <<: *single
    entrypoint: ["/opt/nadine/bin/vision", "--config", "/opt/nadine/configs/default.yaml"]
  asr-bridge:
    <<: *single
    entrypoint: ["/opt/nadine/bin/asr-bridge", "--config", "/opt/nadine/configs/default.yaml"]
  dashboard:
    <<: *single
    entrypoint: ["/opt/nadine/bin/dashboard", "--config", "/opt/nadine/configs/default.yaml"]

  # ---------------------------------------------------------------- three-host
  perception:
    <<: *host
    hostname: perception
    entrypoint: ["/opt/nadine/bin/nadine-lan-host", "/opt/nadine/bin/nadine", "up", "--config", "/opt/nadine/configs/demo/robot.yaml",
                 "--only", "vision,asr-bridge"]   # the demo config launches no sensor-gateway: the demo is the camera and microphone
    environment:
      <<: *host-env
      NADINE_LAN_ADDRESS: 10.213.80.11
    networks:
      robot: {ipv4_address: 10.213.80.11}
  brain:
    <<: *host
    hostname: brain
    entrypoint: ["/opt/nadine/bin/nadine-lan-host", "/opt/nadine/bin/nadine", "up", "--config", "/opt/nadine/configs/demo/robot.yaml",
                 "--only", "llm-gateway,tool-hub,memory-store,affect-engine,agent"]
    environment:
      <<: *host-env
      NADINE_LAN_ADDRESS: 10.213.80.12
      NADINE_LLM_URL: ${NADINE_LLM_URL:-}
      OPENAI_API_KEY: ${OPENAI_API_KEY:-}
    networks:
      robot: {ipv4_address: 10.213.80.12}
  body:
    <<: *host
    hostname: body
    entrypoint: ["/opt/nadine/bin/nadine-lan-host", "/opt/nadine/bin/nadine", "up", "--config", "/opt/nadine/configs/demo/robot.yaml",
                 "--only", "animation-engine,actuator-sim,actuator-bridge,dashboard"]
    environment:
      <<: *host-env
      NADINE_LAN_ADDRESS: 10.213.80.13
    networks:
      robot: {ipv4_address: 10.213.80.13}

networks:
  robot:
    internal: true
    ipam:
      config:
        - subnet: 10.213.80.0/24

volumes:
  nadine-data:
