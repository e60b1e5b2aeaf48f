# forest_wind: a seeded random forest with a gusty wind zone across the middle.
#
# Start (0, 0, 1.2), goal (26, 0, 1.2). 60 trees (radius 0.15-0.35 m, 5 m tall) placed
# in x in [3, 23], y in [-7, 7] with >= 1.0 m between trunks and 1.5 m kept free around
# the start and the goal; the layout changes with the seed (scenario seed or a bench's
# seed_override). The zone `wind` (x in [10, 16]) pushes along +y with 1.5 m/s^2 plus a
# gust: a 0.2 Hz sinusoid of 0.3 m/s^2 and Ornstein-Uhlenbeck turbulence (sigma 0.3 m/s^2,
# correlation time 1 s). The depth camera sees the trunks: this is the heavy rendering case
# of the sim-speed figure.
name: forest_wind
seed: 11
time_limit_s: 90
world:
  min: [-3, -9, -1]
  max: [29, 9, 5]
  ground: true
forest:
  count: 60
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
      min: [10, -9, -1]
      max: [16, 9, 5]
      force: [0, 1.5, 0]
      ramp_s: 0.5
      gust:
        amplitude: [0, 0.3, 0]
        frequency_hz: 0.2
        turbulence_sigma: [0.3, 0.3, 0.1]
        turbulence_tau_s: 1.0
start:
  position: [0, 0, 1.2]
  yaw_deg: 0
goals:
  - position: [26, 0, 1.2]
