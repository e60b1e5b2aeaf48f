	# The whole stack as separate processes over Fast DDS, in real time (scripts/demo):
#   build/apps/gust_launch config/launch/demo.yaml [--domain N] [--log-dir DIR] [--set ...]
# gust_launch starts every process with `--domain <domain> --dds-profile <dds_profile>`
# added to its args (after them, or before them with dds_args: prepend), prefixes its log
# lines with its name, restarts it per `restart`, forwards SIGINT and stops all cleanly.
# Paths are relative to the repository root (the processes' working directory).
# The schema: components/launch/include/gust/launch/launch_config.hpp.
#
# The flight's processes run at nice -5 (as root; otherwise at the launch's priority):
# starved of CPU, the estimator drops poses and the sim's autopilot lands the vehicle.
#
# Process names are a contract: docker/compose.yaml has one service per process here.
name: demo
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
  # The simulator flies the scenario in real time once the components are up; when it
  # ends (goal reached, collision, time limit) it prints its JSON summary and everything
  # stops, the launch exiting with the sim's code.
  - name: sim
    app: gust_sim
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

--overrides--
domain=5
nmpc.restart=never
nmpc.args+=[-v]