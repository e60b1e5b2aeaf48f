# The whole stack flying through gust_px4, with a PX4-like peer in gust_sim's place
# (tests/px4/px4_peer.hpp): the peer speaks PX4 v1.16's uXRCE-DDS topics (rt/fmu/out/...,
# rt/fmu/in/...) and flies the simulated vehicle with PX4's offboard logic; gust_px4
# turns them into Gust's topics and back (docs/hardware.md). The peer is a test program
# (build/tests/px4/gust_px4_peer; another build folder: --set sim.command=PATH):
#   build/apps/gust_launch config/launch/px4_peer.yaml [--domain N] [--log-dir DIR]
# Everything else is config/launch/demo.yaml's.
name: px4_peer
domain: 100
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
    args: [-o, build/demo.gustbag, --overwrite]   # scripts/demo: into its log folder
    restart: never
    required: false
  # The flight-controller interface: PX4's topics <-> Gust's.
  - name: px4
    app: gust_px4
    nice: -5
    args: [--config, config/px4.yaml]
    restart: never           # a restarted gust_px4 would re-engage offboard: not by itself
    required: true
  # The PX4-like peer flies the scenario in real time (as gust_sim in demo.yaml: when the
  # run ends it prints its JSON summary and everything stops with its exit code).
  - name: sim
    command: build/tests/px4/gust_px4_peer
    dds_args: append
    nice: -5
    args: [--scenario, config/scenarios/wind_corridor.yaml, --json]
    restart: never
    required: true
    ends_launch: true
    start_delay_s: 2
  # The scenario's goal, kept published (latched) so a restarted frontend gets it again.
  - name: goal
    app: gust_topic
    args: [pub, goal, '{id: 1, x: 18, y: 0, z: 1.2}', --wait, 15, --keep]
    dds_args: prepend        # gust_topic takes the DDS options before its subcommand
    restart: on-failure
    max_restarts: 3
    required: true
    start_delay_s: 3
