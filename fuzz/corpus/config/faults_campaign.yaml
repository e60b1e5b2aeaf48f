
# The fault campaign of issue 20 (gust_bench --faults): each fault is a hostile or broken
# peer on the bus while the stack flies; every row must finish without a collision.
#   gust_bench --scenario config/scenarios/wind_corridor.yaml --faults config/faults/campaign.yaml --seeds 5
faults:
  - {name: rogue_setpoints, kind: rogue_setpoint, start_s: 3.0}   # zeros from a second writer, 100 Hz
  - {name: force_1e6, kind: force_outlier, start_s: 3.0}          # 1e6 m/s^2 marked valid, 20 Hz
  - {name: stray_corridors, kind: stray_corridor, start_s: 2.0}   # corridors for other path ids, 2 Hz
  - {name: bad_corridors, kind: bad_corridor, start_s: 4.0, duration_s: 2.0}  # 0 halfspaces / 1e6 normals
  - {name: bad_odometry, kind: bad_odometry, start_s: 2.0}        # NaN / non-unit quaternion, 100 Hz
  - {name: stale_odometry, kind: stale_odometry, start_s: 3.0}    # 1 s old poses, 100 Hz
  # Network and process faults (through each component's ComponentBus):
  - {name: sensor_loss_10, kind: loss, topic: "*", probability: 0.1, start_s: 0.0}  # every sensor topic, whole flight
  - {name: odometry_delay, kind: delay, topic: odometry, delay_s: 0.1, start_s: 2.0}
  - {name: freeze_estimator, kind: freeze, component: force_estimator, start_s: 4.0, duration_s: 2.0}
  - {name: freeze_mapping, kind: freeze, component: mapping, start_s: 4.0, duration_s: 2.0}
  - {name: freeze_frontend, kind: freeze, component: frontend, start_s: 4.0, duration_s: 2.0}
  - {name: freeze_corridor, kind: freeze, component: corridor, start_s: 4.0, duration_s: 2.0}
  - {name: freeze_nmpc, kind: freeze, component: nmpc, start_s: 4.0, duration_s: 1.0}
  - {name: restart_estimator, kind: restart, component: force_estimator, start_s: 4.0}
  - {name: restart_mapping, kind: restart, component: mapping, start_s: 4.0}
  - {name: restart_frontend, kind: restart, component: frontend, start_s: 4.0}
  - {name: restart_corridor, kind: restart, component: corridor, start_s: 4.0}
  - {name: restart_nmpc, kind: restart, component: nmpc, start_s: 4.0}
