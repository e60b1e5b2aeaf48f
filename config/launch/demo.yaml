# The whole stack as separate processes over Fast DDS, in real time (scripts/demo).
# gust_launch starts every process with `--domain <domain> --dds-profile <dds_profile>`
# appended to its args, prefixes its log lines with its name, restarts it per `restart`,
# forwards SIGINT and stops all cleanly. Paths are relative to the repository root.
name: demo
domain: 100
dds_profile: config/dds/local.xml
processes:
  - name: mapping
    app: gust_mapping
    args: [--config, config/mapping.yaml]
    restart: on-failure      # never | on-failure | always
    required: true
  - name: force_estimator
    app: gust_force_estimator
    args: [--config, config/force_estimator.yaml]
    restart: on-failure
    required: true
  - name: frontend
    app: gust_frontend
    args: [--config, config/frontend.yaml]
    restart: on-failure
    required: true
  - name: corridor
    app: gust_corridor
    args: [--config, config/corridor.yaml]
    restart: on-failure
    required: true
  - name: nmpc
    app: gust_nmpc
    args: [--config, config/nmpc.yaml]
    restart: on-failure
    required: true
  - name: record
    app: gust_record
    args: [-o, build/demo-logs/demo.gustbag, --overwrite]
    restart: never
    required: false
  - name: sim
    app: gust_sim
    args: [--scenario, config/scenarios/wind_corridor.yaml, --json]
    restart: never
    required: true
