# The stack on a PX4 vehicle (SITL or real) through the Micro XRCE-DDS Agent, without a
# simulator (docs/hardware.md): demo.yaml's components with gust_px4 in gust_sim's place.
# PX4's Agent must be on the same DDS domain (PX4's UXRCE_DDS_DOM_ID, 0 by default):
#   build/apps/gust_launch config/launch/px4.yaml --domain 0
#   build/apps/gust_topic --domain 0 pub goal '{id: 1, x: 0, y: 5, z: 2}'   # ENU: 5 m north, 2 m up
# A depth source must publish depth_points (gust::msg::PointCloud); it is not started here.
# Runs until SIGINT (Ctrl-C); nothing ends it by itself.
name: px4
domain: 0
dds_profile: config/dds/local.xml
stop_timeout_s: 5
processes:
  - name: mapping
    app: gust_mapping
    nice: -5                 # real time: ahead of builds and benchmarks on a loaded machine
    # The map across restarts (config/mapping.yaml, state_file): a restarted mapper with
    # an empty map lets the planners through walls not seen again yet. scripts/demo and
    # the flight tests put it into the launch's log folder; a file older than
    # state_max_age_s (bus clock) is not restored.
    args: [--config, config/mapping.yaml, --state-file, build/demo-mapping.state]
    restart: on-failure      # never | on-failure | always
    max_restarts: 3
    required: true
  - name: force_estimator
    app: gust_force_estimator
    nice: -5
    args: [--config, config/force_estimator.yaml]
    restart: on-failure
    max_restarts: 3
    required: true
  - name: frontend
    app: gust_frontend
    nice: -5
    args: [--config, config/frontend.yaml]
    restart: on-failure
    max_restarts: 3
    restart_delay_s: 0.5
    required: true
  - name: corridor
    app: gust_corridor
    nice: -5
    args: [--config, config/corridor.yaml]
    restart: on-failure
    max_restarts: 3
    required: true
  - name: nmpc
    app: gust_nmpc
    nice: -5
    args: [--config, config/nmpc.yaml]
    restart: on-failure
    max_restarts: 3
    required: true
  - name: record
    app: gust_record
    args: [-o, build/px4.gustbag, --overwrite]
    restart: never
    required: false
  # The flight-controller interface: PX4's topics <-> Gust's.
  - name: px4
    app: gust_px4
    nice: -5
    args: [--config, config/px4.yaml]
    restart: never           # a restarted gust_px4 would re-engage offboard: not by itself
    required: true
