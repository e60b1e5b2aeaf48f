# turbulent_forest: a dense forest in turbulent wind (issue 16's first class).
#
# Start (0, 0, 1.2), goal (26, 0, 1.2). 70 seeded trees (radius 0.15-0.35 m, at least
# 1.0 m apart surface to surface) fill x in [3, 23], y in [-7, 7]. Between x = 4 and 22
# the zone `wind` blows a mean (0, 1.6, 0) m/s^2 with Ornstein-Uhlenbeck turbulence of
# sigma (1.0, 1.0, 0.3) m/s^2 and correlation time 0.5 s: the force changes faster than a
# planner can replan for, so the estimator's nominal force (a 2 s median) and its residual
# bound (what the NMPC's reachable set covers) have to carry the flight. Seeds change the
# forest, the turbulence and the sensor noise.
name: turbulent_forest
seed: 21
time_limit_s: 90
world:
  min: [-3, -9, -1]
  max: [29, 9, 5]
  ground: true
forest:
  count: 70
  radius_min_m: 0.15
  radius_max_m: 0.35
  height_m: 5.0
  region_min: [3, -7]
  region_max: [23, 7]
  min_gap_m: 1.0
  keep_out_m: 1.5
forces:
  zones:
    - name: wind
      min: [4, -9, -1]
      max: [22, 9, 5]
      force: [0, 1.6, 0]
      ramp_s: 0.5
      gust:
        turbulence_sigma: [1.0, 1.0, 0.3]
        turbulence_tau_s: 0.5
start:
  position: [0, 0, 1.2]
  yaw_deg: 0
goals:
  - position: [26, 0, 1.2]
