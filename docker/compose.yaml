# The Gust stack as containers: one service per process of config/launch/demo.yaml, all
# from one image (docker/Dockerfile). docs/deployment.md explains the choices.
#
#   docker-compose -f docker/compose.yaml build
#   docker-compose -f docker/compose.yaml --profile sim up        # simulated flight
#   docker-compose -f docker/compose.yaml --profile vehicle up    # on the vehicle computer
#   docker-compose -f docker/compose.yaml run --rm --no-deps frontend \
#       gust_topic --vehicle uav1 --domain 100 pub goal '{id: 2, x: 0, y: 0, z: 1.2}'
#
# Profiles: the components (mapping, force_estimator, frontend, corridor, nmpc) run in
# every profile; `sim` adds gust_sim (the simulated vehicle), the recorder and the
# scenario's goal (GUST_GOAL, kept published); `vehicle` adds only the recorder, the real
# drivers publishing imu, rotor_speeds, pose_measurement and depth_points under the same
# namespace and the goals coming from the ground station. Added to `vehicle`: `px4`
# (gust_px4: a PX4 flight controller's odometry, IMU and ESC telemetry in, setpoints out)
# and `ros2` (gust_ros2_bridge: ROS 2 drivers and rviz2).
#   docker-compose -f docker/compose.yaml --profile vehicle --profile px4 --profile ros2 up
#
# docker/.env sets the vehicle namespace, DDS domain and DDS profile; override any of them
# from the shell (GUST_DOMAIN=101 docker-compose ...).
#
# DDS-Security: every service mounts the keystore folder GUST_KEYSTORE (scripts/security
# writes it; default build/keystore) read-only at /etc/gust/keystore, and
#   GUST_SECURITY_DIR=/etc/gust/keystore docker-compose -f docker/compose.yaml --profile sim up
# turns security on in every process. The image runs as uid 10001: the keys must be
# readable by it (docs/security.md).
#
# Host networking (DDS multicast discovery reaches the other hosts, no port mapping),
# host IPC (the Fast DDS shared-memory transport of config/dds/local.xml between
# containers) and host PID namespace (every container's process would otherwise be PID 1,
# and Fast DDS builds its participant GUIDs and shared-memory liveness checks from PIDs).

x-gust-service: &gust-service
  image: ${GUST_IMAGE:-gust:latest}
  build:
    context: ..
    dockerfile: docker/Dockerfile
  network_mode: host
  ipc: host
  pid: host
  # No `init`: with the host's PID namespace the app is not PID 1, so `docker stop`'s
  # SIGINT reaches it as on the host (and podman refuses an init without a private PID
  # namespace).
  stop_signal: SIGINT
  stop_grace_period: 10s
  restart: on-failure
  environment:
    FASTRTPS_DEFAULT_PROFILES_FILE: /opt/gust/config/dds/${GUST_DDS_PROFILE:-local}.xml
    # Networks without multicast (docs/deployment.md): "address:11811" of a Fast DDS
    # discovery server (config/dds/discovery-server.xml) makes every process, and the
    # healthchecks' gust_topic, discover through it; "" keeps multicast discovery.
    ROS_DISCOVERY_SERVER: ${GUST_DISCOVERY_SERVER:-}
    # DDS-Security (docs/security.md): /etc/gust/keystore turns it on in every process
    # (and the healthchecks' gust_topic, as the mission identity); "" leaves it off.
    GUST_SECURITY_DIR: ${GUST_SECURITY_DIR:-}

x-gust-healthcheck-timing: &gust-healthcheck-timing
  interval: 15s
  timeout: 10s
  retries: 3
  start_period: 30s

services:
  mapping:
    <<: *gust-service
    # The map across restarts (restart: on-failure): the state file lives in a volume, so
    # a restarted container continues the map instead of flying on an empty one (unknown
    # space counts as free to the planners); one older than state_max_age_s
    # (config/mapping.yaml) is not restored.
    command: [gust_mapping, --config, /opt/gust/config/mapping.yaml,
              --state-file, /var/lib/gust/mapping/map.state,
              --vehicle, "${GUST_VEHICLE:-uav1}", --domain, "${GUST_DOMAIN:-100}",
              --log-level, "${GUST_LOG_LEVEL:-info}"]
    volumes:
      - ${GUST_KEYSTORE:-../build/keystore}:/etc/gust/keystore:ro
      - ../config/mapping.yaml:/opt/gust/config/mapping.yaml:ro
      - ../config/dds:/opt/gust/config/dds:ro
      - mapping_state:/var/lib/gust/mapping
    healthcheck:
      <<: *gust-healthcheck-timing
      # The latched map: there as soon as something is mapped.
      test: [CMD, gust_topic, --vehicle, "${GUST_VEHICLE:-uav1}", --domain, "${GUST_DOMAIN:-100}",
             --log-level, warn, echo, occupancy_map, --count, "1", --timeout, "8", --max-items, "0"]

  force_estimator:
    <<: *gust-service
    command: [gust_force_estimator, --config, /opt/gust/config/force_estimator.yaml,
              --vehicle, "${GUST_VEHICLE:-uav1}", --domain, "${GUST_DOMAIN:-100}",
              --log-level, "${GUST_LOG_LEVEL:-info}"]
    volumes:
      - ${GUST_KEYSTORE:-../build/keystore}:/etc/gust/keystore:ro
      - ../config/force_estimator.yaml:/opt/gust/config/force_estimator.yaml:ro
      - ../config/dds:/opt/gust/config/dds:ro
    healthcheck:
      <<: *gust-healthcheck-timing
      test: [CMD, gust_topic, --vehicle, "${GUST_VEHICLE:-uav1}", --domain, "${GUST_DOMAIN:-100}",
             --log-level, warn, echo, odometry, --count, "1", --timeout, "8", --max-items, "0"]

  frontend:
    <<: *gust-service
    command: [gust_frontend, --config, /opt/gust/config/frontend.yaml,
              --vehicle, "${GUST_VEHICLE:-uav1}", --domain, "${GUST_DOMAIN:-100}",
              --log-level, "${GUST_LOG_LEVEL:-info}"]
    volumes:
      - ${GUST_KEYSTORE:-../build/keystore}:/etc/gust/keystore:ro
      - ../config/frontend.yaml:/opt/gust/config/frontend.yaml:ro
      - ../config/dds:/opt/gust/config/dds:ro
    healthcheck:
      <<: *gust-healthcheck-timing
      # The latched planner state, published from the start (WAIT_GOAL).
      test: [CMD, gust_topic, --vehicle, "${GUST_VEHICLE:-uav1}", --domain, "${GUST_DOMAIN:-100}",
             --log-level, warn, echo, planner_status, --count, "1", --timeout, "8"]

  corridor:
    <<: *gust-service
    command: [gust_corridor, --config, /opt/gust/config/corridor.yaml,
              --vehicle, "${GUST_VEHICLE:-uav1}", --domain, "${GUST_DOMAIN:-100}",
              --log-level, "${GUST_LOG_LEVEL:-info}"]
    volumes:
      - ${GUST_KEYSTORE:-../build/keystore}:/etc/gust/keystore:ro
      - ../config/corridor.yaml:/opt/gust/config/corridor.yaml:ro
      - ../config/dds:/opt/gust/config/dds:ro
    healthcheck:
      <<: *gust-healthcheck-timing
      # Corridors only go out once a path exists: check the writer is on the domain.
      test: [CMD-SHELL, "gust_topic --vehicle ${GUST_VEHICLE:-uav1} --domain ${GUST_DOMAIN:-100} --log-level warn
             list --duration 3 | grep -Eq '^${GUST_VEHICLE:-uav1}/corridor +[^ ]+ +writers=[1-9]'"]

  nmpc:
    <<: *gust-service
    command: [gust_nmpc, --config, /opt/gust/config/nmpc.yaml,
              --vehicle, "${GUST_VEHICLE:-uav1}", --domain, "${GUST_DOMAIN:-100}",
              --log-level, "${GUST_LOG_LEVEL:-info}"]
    volumes:
      - ${GUST_KEYSTORE:-../build/keystore}:/etc/gust/keystore:ro
      - ../config/nmpc.yaml:/opt/gust/config/nmpc.yaml:ro
      - ../config/dds:/opt/gust/config/dds:ro
    healthcheck:
      <<: *gust-healthcheck-timing
      # 20 Hz whatever the state (its health field tells whether it is solving).
      test: [CMD, gust_topic, --vehicle, "${GUST_VEHICLE:-uav1}", --domain, "${GUST_DOMAIN:-100}",
             --log-level, warn, echo, nmpc_status, --count, "1", --timeout, "8"]

  record:
    <<: *gust-service
    profiles: [sim, vehicle]
    restart: "no"
    command: [gust_record, -o, /var/lib/gust/bags/demo.gustbag, --overwrite,
              --vehicle, "${GUST_VEHICLE:-uav1}", --domain, "${GUST_DOMAIN:-100}",
              --log-level, "${GUST_LOG_LEVEL:-info}"]
    volumes:
      - ${GUST_KEYSTORE:-../build/keystore}:/etc/gust/keystore:ro
      - ../config/dds:/opt/gust/config/dds:ro
      - bags:/var/lib/gust/bags
    healthcheck:
      <<: *gust-healthcheck-timing
      # The bag is created at start and grows with every batch.
      test: [CMD, test, -s, /var/lib/gust/bags/demo.gustbag]

  sim:
    <<: *gust-service
    profiles: [sim]
    restart: "no"
    # After the components, so their readers are up when the first samples go out.
    depends_on:
      mapping: {condition: service_started}
      force_estimator: {condition: service_started}
      frontend: {condition: service_started}
      corridor: {condition: service_started}
      nmpc: {condition: service_started}
    command: [gust_sim, --scenario, "/opt/gust/config/scenarios/${GUST_SCENARIO:-wind_corridor}.yaml", --json,
              --vehicle, "${GUST_VEHICLE:-uav1}", --domain, "${GUST_DOMAIN:-100}",
              --log-level, "${GUST_LOG_LEVEL:-info}"]
    volumes:
      - ${GUST_KEYSTORE:-../build/keystore}:/etc/gust/keystore:ro
      - ../config/scenarios:/opt/gust/config/scenarios:ro
      - ../config/dds:/opt/gust/config/dds:ro
    healthcheck:
      <<: *gust-healthcheck-timing
      test: [CMD, gust_topic, --vehicle, "${GUST_VEHICLE:-uav1}", --domain, "${GUST_DOMAIN:-100}",
             --log-level, warn, echo, imu, --count, "1", --timeout, "8", --max-items, "0"]

  # The scenario's goal, kept published (latched) so a restarted frontend gets it again.
  goal:
    <<: *gust-service
    profiles: [sim]
    depends_on:
      frontend: {condition: service_started}
    command: [gust_topic, --vehicle, "${GUST_VEHICLE:-uav1}", --domain, "${GUST_DOMAIN:-100}",
              --log-level, "${GUST_LOG_LEVEL:-info}",
              pub, goal, "${GUST_GOAL}", --wait, "15", --keep]
    volumes:
      - ${GUST_KEYSTORE:-../build/keystore}:/etc/gust/keystore:ro
      - ../config/dds:/opt/gust/config/dds:ro
    healthcheck:
      <<: *gust-healthcheck-timing
      test: [CMD, gust_topic, --vehicle, "${GUST_VEHICLE:-uav1}", --domain, "${GUST_DOMAIN:-100}",
             --log-level, warn, echo, goal, --count, "1", --timeout, "8"]

  # A PX4 flight controller (profile px4, with `vehicle`): gust_px4 speaks PX4's uXRCE-DDS
  # topics (the Micro XRCE-DDS Agent runs next to it, outside this file), feeds
  # pose_measurement, imu and rotor_speeds, and flies the NMPC's setpoints in offboard
  # (docs/hardware.md). Never restarted by compose: a restarted gust_px4 must not put the
  # vehicle back into offboard by itself.
  px4:
    <<: *gust-service
    profiles: [px4]
    restart: "no"
    command: [gust_px4, --config, /opt/gust/config/px4.yaml,
              --vehicle, "${GUST_VEHICLE:-uav1}", --domain, "${GUST_DOMAIN:-100}",
              --log-level, "${GUST_LOG_LEVEL:-info}"]
    volumes:
      - ${GUST_KEYSTORE:-../build/keystore}:/etc/gust/keystore:ro
      - ../config/px4.yaml:/opt/gust/config/px4.yaml:ro
      - ../config/dds:/opt/gust/config/dds:ro
    healthcheck:
      <<: *gust-healthcheck-timing
      # Its offboard state machine reports at 2 Hz whatever the state.
      test: [CMD, gust_topic, --vehicle, "${GUST_VEHICLE:-uav1}", --domain, "${GUST_DOMAIN:-100}",
             --log-level, warn, echo, offboard_status, --count, "1", --timeout, "8"]

  # ROS 2 drivers and tools on the wire (profile ros2): a camera's PointCloud2, an IMU, a
  # VIO odometry and rviz2's goal in; nav_msgs/Path and markers out (docs/ros2.md).
  ros2_bridge:
    <<: *gust-service
    profiles: [ros2]
    command: [gust_ros2_bridge, --config, /opt/gust/config/ros2_bridge.yaml,
              --vehicle, "${GUST_VEHICLE:-uav1}", --domain, "${GUST_DOMAIN:-100}",
              --log-level, "${GUST_LOG_LEVEL:-info}"]
    volumes:
      - ${GUST_KEYSTORE:-../build/keystore}:/etc/gust/keystore:ro
      - ../config/ros2_bridge.yaml:/opt/gust/config/ros2_bridge.yaml:ro
      - ../config/dds:/opt/gust/config/dds:ro
    healthcheck:
      <<: *gust-healthcheck-timing
      # Healthy when the camera's clouds come through it.
      test: [CMD, gust_topic, --vehicle, "${GUST_VEHICLE:-uav1}", --domain, "${GUST_DOMAIN:-100}",
             --log-level, warn, echo, depth_points, --count, "1", --timeout, "8", --max-items, "0"]

volumes:
  bags:
  mapping_state:
