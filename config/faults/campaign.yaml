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
