# gap_crosswind: a gusty cross-wind through two walls with narrow gaps (issue 16).
#
# Start (0, 0, 1.2), goal (15, 0, 1.2). Two walls cross the way, floor to ceiling: at
# x = 5 with a 1.5 m gap for y in [0.25, 1.75], at x = 10 with a 1.5 m gap for y in
# [-1.75, -0.25], so the vehicle weaves across the wind. The zone `wind` (x in [2, 13])
# pushes along +y with a mean 2.5 m/s^2, a 0.6 m/s^2 sinusoidal gust at 0.3 Hz and OU
# turbulence (sigma 0.3 / 0.5 / 0.2 m/s^2, tau 1 s). Through a gap the body ellipsoid
# (r 0.22 m) has about 0.5 m to each side. Seeds change the turbulence and the noise.
name: gap_crosswind
seed: 31
time_limit_s: 60
world:
  min: [-3, -6, -1]
  max: [18, 6, 4]
  ground: true
obstacles:
  - {type: wall, from: [5, -6], to: [5, 0.25], thickness: 0.2, height: 4.0}
  - {type: wall, from: [5, 1.75], to: [5, 6], thickness: 0.2, height: 4.0}
  - {type: wall, from: [10, -6], to: [10, -1.75], thickness: 0.2, height: 4.0}
  - {type: wall, from: [10, -0.25], to: [10, 6], thickness: 0.2, height: 4.0}
forces:
  zones:
    - name: wind
      min: [2, -6, -1]
      max: [13, 6, 4]
      force: [0, 2.5, 0]
      ramp_s: 0.5
      gust:
        amplitude: [0, 0.6, 0]
        frequency_hz: 0.3
        turbulence_sigma: [0.3, 0.5, 0.2]
        turbulence_tau_s: 1.0
start:
  position: [0, 0, 1.2]
  yaw_deg: 0
goals:
  - position: [15, 0, 1.2]
